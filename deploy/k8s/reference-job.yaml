# An Indexed Job: pod I of N renders samples [I·SPP/N, (I+1)·SPP/N) of one
# reference frame into /work/parts/part-I.part on a shared volume; then
# merge-job.yaml joins them. Edit N (completions), SPP, SIZE and INPUT, then:
#
#   kubectl apply -f deploy/k8s/reference-job.yaml
#   kubectl wait --for=condition=complete --timeout=24h job/eyelight-reference
#   kubectl apply -f deploy/k8s/merge-job.yaml
#
# The image holds the eyelight binary and the repository's assets
# (deploy/k8s/Dockerfile); the volume claim `eyelight-work` (ReadWriteMany)
# holds the parts and the result.
apiVersion: batch/v1
kind: Job
metadata:
  name: eyelight-reference
spec:
  completionMode: Indexed
  completions: 64
  parallelism: 64
  backoffLimitPerIndex: 2
  maxFailedIndexes: 0
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: reference
          image: eyelight:latest
          imagePullPolicy: IfNotPresent
          env:
            - name: N
              value: "64"
            - name: SPP
              value: "4096"
            - name: SIZE
              value: "1920x1080"
            - name: INPUT
              value: "assets/scenarios/cloister.ron"
          command: ["/bin/sh", "-c"]
          args:
            - |
              set -eu
              I=$JOB_COMPLETION_INDEX
              A=$((I * SPP / N)); B=$(((I + 1) * SPP / N))
              if [ "$A" -ge "$B" ]; then exit 0; fi
              mkdir -p /work/parts
              exec eyelight reference "$INPUT" "/work/parts/part-$I.part" \
                --spp "$SPP" --size "$SIZE" --samples "$A..$B"
          resources:
            requests:
              cpu: "4"
              memory: 2Gi
          volumeMounts:
            - name: work
              mountPath: /work
      volumes:
        - name: work
          persistentVolumeClaim:
            claimName: eyelight-work
