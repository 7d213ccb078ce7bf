# A Kubernetes Indexed Job: one pod per shard. The shard index is JOB_COMPLETION_INDEX; the
# count is `completions`, passed as MODEX_SHARD_COUNT (Kubernetes does not export it).
# The results volume must be shared (ReadWriteMany); merge afterwards with
#   cargo xtask merge /results --config docs/cluster/design-sweep.toml
apiVersion: batch/v1
kind: Job
metadata:
  name: modex-design-sweep
spec:
  completionMode: Indexed
  completions: 16
  parallelism: 16
  backoffLimit: 4
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: modex:latest            # an image with the workspace built (cargo xtask works)
          workingDir: /modex
          command: ["cargo", "xtask", "sweep", "docs/cluster/design-sweep.toml", "--out", "/results"]
          env:
            - name: MODEX_SHARD_COUNT
              value: "16"
          resources:
            requests: {cpu: "2", memory: "2Gi"}
          volumeMounts:
            - {name: results, mountPath: /results}
      volumes:
        - name: results
          persistentVolumeClaim: {claimName: modex-results}
