# The image the Jobs run: the eyelight binary, the repository's assets and
# Mesa's lavapipe (a Vulkan device for sweeps on nodes without a GPU).
#   docker build -f deploy/k8s/Dockerfile -t eyelight:latest .
FROM rust:1-bookworm AS build
WORKDIR /src
COPY . .
RUN cargo build --release --locked
FROM debian:bookworm-slim
RUN apt-get update && apt-get install -y --no-install-recommends mesa-vulkan-drivers libvulkan1 \
    && rm -rf /var/lib/apt/lists/*
WORKDIR /eyelight
COPY --from=build /src/target/release/eyelight /usr/local/bin/eyelight
COPY --from=build /src/assets ./assets
