# Workers for a crosscut sweep as a Kubernetes Indexed Job: `parallelism` pods, each one
# crosscut-worker dialling the server Service, leaving when the queue stays empty.
# The image is any Debian 12 image with crosscut built (README: bash scripts/main-job.sh).
#   kubectl create secret generic crosscut --from-file=token=token --from-file=ca.pem=ca.pem
#   kubectl apply -f deploy/kubernetes-workers.yaml
apiVersion: batch/v1
kind: Job
metadata:
  name: crosscut-workers
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimit: 16
  template:
    spec:
      restartPolicy: OnFailure
      # SIGTERM on eviction: the worker returns its leases at once.
      terminationGracePeriodSeconds: 30
      containers:
        - name: worker
          image: crosscut:latest
          command: ["crosscut-worker"]
          args:
            - --server=crosscut-server:50051
            - --token-file=/etc/crosscut/token
            - --tls-ca=/etc/crosscut/ca.pem
            - --jobs=2
            - --threads=2
            - --exit-when-idle=300
          env:
            - name: POD_NAME
              valueFrom: {fieldRef: {fieldPath: metadata.name}}
          resources:
            requests: {cpu: "4", memory: 4Gi}
            limits: {cpu: "4", memory: 8Gi}
          volumeMounts:
            - {name: secret, mountPath: /etc/crosscut, readOnly: true}
      volumes:
        - name: secret
          secret: {secretName: crosscut}
