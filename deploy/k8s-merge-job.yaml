# Merges the shard summaries of deploy/k8s-indexed-job.yaml into /data/nightly/merged
# (summary.jsonl, summary.csv, dashboard.html). Apply once Job meshprep-nightly is complete.
# SHARDS must match the Indexed Job's completions.
apiVersion: batch/v1
kind: Job
metadata:
  name: meshprep-merge
  labels: {app.kubernetes.io/name: meshprep, app.kubernetes.io/component: merge}
spec:
  backoffLimit: 2
  template:
    metadata:
      labels: {app.kubernetes.io/name: meshprep, app.kubernetes.io/component: merge}
    spec:
      restartPolicy: Never
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile: {type: RuntimeDefault}
      containers:
        - name: merge
          image: meshprep:latest
          imagePullPolicy: IfNotPresent
          env:
            - {name: SHARDS, value: "4"}
            - {name: ROOT, value: /data/nightly}
          command: ["/bin/bash", "-c"]
          args:
            - |
              set -u
              dirs=()
              for ((i = 0; i < SHARDS; i++)); do dirs+=("$ROOT/shard-$i"); done
              meshprep batch --merge "${dirs[@]}" --output-dir "$ROOT/merged"
              echo "merged exit code $?"
              test -f "$ROOT/merged/summary.jsonl"
          resources:
            requests: {cpu: "1", memory: 1Gi}
            limits: {cpu: "1", memory: 2Gi}
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
          volumeMounts:
            - {name: data, mountPath: /data}
      volumes:
        - name: data
          persistentVolumeClaim: {claimName: meshprep-data}
