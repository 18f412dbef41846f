# The merge after k8s-generate.yaml has completed (see there).
apiVersion: batch/v1
kind: Job
metadata:
  name: pbg-data-merge
spec:
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: partialbigrasp-data:latest
          command: ["partialbigrasp-data", "merge", "--out", "/data/partialbigrasp-v2"]
          resources:
            requests: { cpu: "1", memory: "1Gi" }
          volumeMounts:
            - { name: data, mountPath: /data }
      volumes:
        - name: data
          persistentVolumeClaim: { claimName: pbg-data }
