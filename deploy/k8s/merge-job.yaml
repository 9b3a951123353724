# The merge step of reference-job.yaml (or, with the command swapped as
# below, of sweep-job.yaml), run once the Indexed Job has completed:
#
#   kubectl wait --for=condition=complete --timeout=24h job/eyelight-reference
#   kubectl apply -f deploy/k8s/merge-job.yaml
#   kubectl logs job/eyelight-merge
apiVersion: batch/v1
kind: Job
metadata:
  name: eyelight-merge
spec:
  backoffLimit: 0
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: eyelight:latest
          imagePullPolicy: IfNotPresent
          command: ["/bin/sh", "-c"]
          args:
            # A sweep: eyelight sweep --merge /work/shards/shard-* --out /work/sweep
            - exec eyelight merge /work/reference.exr /work/parts/part-*.part
          resources:
            requests:
              cpu: "1"
              memory: 4Gi
          volumeMounts:
            - name: work
              mountPath: /work
      volumes:
        - name: work
          persistentVolumeClaim:
            claimName: eyelight-work
