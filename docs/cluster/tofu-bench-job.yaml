# A tofu benchmark as a Kubernetes Indexed Job: pod k runs shard k of N (JOB_COMPLETION_INDEX ->
# --shard k/N), writing to a shared volume; `tofu bench merge` runs once all pods succeeded:
#
#   kubectl apply -f docs/cluster/tofu-bench-job.yaml
#   kubectl wait --for=condition=complete job/tofu-bench --timeout=4h
#   kubectl run tofu-merge --rm -i --restart=Never --image=ghcr.io/example/tofu:latest \
#     --overrides='...same volumes...' -- tofu bench merge /runs/faust/shard-* -o /runs/faust/all
#
# The image holds the tofu binary; the claims `tofu-data` (FAUST, read-only) and `tofu-runs`
# (outputs, the basis cache) are the cluster's. A pod that fails is restarted (backoffLimitPerIndex)
# and resumes from its journal.
apiVersion: batch/v1
kind: Job
metadata:
  name: tofu-bench
spec:
  completionMode: Indexed
  completions: 16
  parallelism: 16
  backoffLimitPerIndex: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: ghcr.io/example/tofu:latest
          command: ["sh", "-c"]
          args:
            - >-
              tofu bench
              --data /data/faust
              --pairs /data/faust/pairs_100.txt
              --methods init,icp,zoomout
              --shard "${JOB_COMPLETION_INDEX}/16"
              --jobs 4
              --cache /runs/faust/cache
              --resume
              -o "/runs/faust/shard-${JOB_COMPLETION_INDEX}"
          resources:
            requests:
              cpu: "4"
              memory: 8Gi
            limits:
              memory: 8Gi
          volumeMounts:
            - name: data
              mountPath: /data
              readOnly: true
            - name: runs
              mountPath: /runs
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: tofu-data
            readOnly: true
        - name: runs
          persistentVolumeClaim:
            claimName: tofu-runs
