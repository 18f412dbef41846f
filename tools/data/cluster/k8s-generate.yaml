# A Kubernetes Indexed Job: one pod per shard of `partialbigrasp-data generate`,
# all writing to one shared volume (a ReadWriteMany claim named pbg-data), then
# k8s-merge.yaml once it has completed:
#
#   kubectl apply -f tools/data/cluster/k8s-generate.yaml
#   kubectl wait --for=condition=complete job/pbg-data --timeout=24h
#   kubectl apply -f tools/data/cluster/k8s-merge.yaml
#
# The image is any image with `partialbigrasp-data` on its PATH, e.g. one built
# with `cargo install --path tools/data`; set SHARDS and completions together.
apiVersion: batch/v1
kind: Job
metadata:
  name: pbg-data
spec:
  completions: 32
  parallelism: 32
  completionMode: Indexed
  backoffLimitPerIndex: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: generate
          image: partialbigrasp-data:latest
          env:
            - name: SHARDS
              value: "32"
          command: ["sh", "-c"]
          args:
            - partialbigrasp-data generate --out /data/partialbigrasp-v2 --recipe v2 --threads 8 --shard "$JOB_COMPLETION_INDEX/$SHARDS"
          resources:
            requests: { cpu: "8", memory: "1Gi" }
            limits: { memory: "2Gi" }
          volumeMounts:
            - { name: data, mountPath: /data }
      volumes:
        - name: data
          persistentVolumeClaim: { claimName: pbg-data }
