# An Indexed Job: pod I of N runs shard I/N of a sweep into
# /work/shards/shard-I; then merge-job.yaml with the sweep command joins them.
# Each pod needs a Vulkan device (a GPU node with its device plugin, or
# Mesa's lavapipe in the image).
#
#   kubectl apply -f deploy/k8s/sweep-job.yaml
#   kubectl wait --for=condition=complete --timeout=24h job/eyelight-sweep
apiVersion: batch/v1
kind: Job
metadata:
  name: eyelight-sweep
spec:
  completionMode: Indexed
  completions: 16
  parallelism: 16
  backoffLimitPerIndex: 2
  maxFailedIndexes: 0
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: sweep
          image: eyelight:latest
          imagePullPolicy: IfNotPresent
          env:
            - name: N
              value: "16"
            - name: INPUT
              value: "assets/scenarios/cornell.ron"
          command: ["/bin/sh", "-c"]
          args:
            - |
              set -eu
              I=$JOB_COMPLETION_INDEX
              exec eyelight sweep "$INPUT" --shard "$I/$N" --out "/work/shards/shard-$I"
          resources:
            requests:
              cpu: "2"
              memory: 2Gi
          volumeMounts:
            - name: work
              mountPath: /work
      volumes:
        - name: work
          persistentVolumeClaim:
            claimName: eyelight-work
