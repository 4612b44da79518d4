# A nightly meshprep batch on Kubernetes: an Indexed Job of N pods, pod i running
# `meshprep batch --shard i/N` into /data/nightly/shard-i on a shared (ReadWriteMany) volume,
# then a merge Job that joins the shard summaries into /data/nightly/merged.
#
#   kubectl apply -f deploy/k8s-indexed-job.yaml                      # the shards (Job "meshprep-nightly")
#   kubectl wait --for=condition=complete --timeout=12h job/meshprep-nightly
#   kubectl apply -f deploy/k8s-merge-job.yaml                        # the merge (Job "meshprep-merge")
#
# Before the next night delete both Jobs (kubectl delete job meshprep-nightly meshprep-merge),
# or set ttlSecondsAfterFinished. The volume keeps the batch roots: unchanged bodies are skipped,
# and the merged dashboard compares against the previous night.
#
# N is set twice and must agree: spec.completions and the SHARDS variable.
# The image is docker/Dockerfile's (user 10001); push it to your registry and set `image:`.
apiVersion: batch/v1
kind: Job
metadata:
  name: meshprep-nightly
  labels: {app.kubernetes.io/name: meshprep, app.kubernetes.io/component: batch}
spec:
  completionMode: Indexed
  completions: 4
  parallelism: 4
  backoffLimit: 4          # a pod that dies (node lost, eviction) is rerun; its shard resumes
  template:
    metadata:
      labels: {app.kubernetes.io/name: meshprep, app.kubernetes.io/component: batch}
    spec:
      restartPolicy: Never
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile: {type: RuntimeDefault}
      containers:
        - name: shard
          image: meshprep:latest
          imagePullPolicy: IfNotPresent
          env:
            - {name: SHARDS, value: "4"}
            - {name: TEMPLATE, value: /data/jobs/cfd.json}
            - {name: INPUTS, value: "/data/bodies/*.stl.gz"}
            - {name: ROOT, value: /data/nightly}
          # JOB_COMPLETION_INDEX is set by Kubernetes for Indexed Jobs. Job failures are recorded
          # in the summary; the pod fails only when its batch did not run to its end.
          command: ["/bin/bash", "-c"]
          args:
            - |
              set -u
              out="$ROOT/shard-$JOB_COMPLETION_INDEX"
              meshprep batch --template "$TEMPLATE" --inputs "$INPUTS" --output-dir "$out" \
                --shard "$JOB_COMPLETION_INDEX/$SHARDS" --jobs 2 --memory-limit-mb 6144 --timeout-s 3600
              echo "batch exit code $?"
              grep -q '"state": "complete"' "$out/batch.json"
          resources:
            requests: {cpu: "2", memory: 8Gi}
            limits: {cpu: "2", memory: 14Gi}   # above 2 x --memory-limit-mb: the batch, not the kernel, stops a big job
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
          volumeMounts:
            - {name: data, mountPath: /data}
            - {name: tmp, mountPath: /tmp}
      volumes:
        - name: data
          persistentVolumeClaim: {claimName: meshprep-data}   # ReadWriteMany: every pod sees every shard
        - name: tmp
          emptyDir: {}
