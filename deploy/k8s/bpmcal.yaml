# bpmcal on Kubernetes: the coordinator as a single-replica StatefulSet owning the SQLite
# database on a persistent volume; workers as a Deployment, one GPU each.
#   kubectl create secret generic bpmcal-tokens \
#     --from-literal=client-token=... --from-literal=worker-token=...
#   kubectl apply -f deploy/k8s/bpmcal.yaml
apiVersion: v1
kind: Service
metadata:
  name: bpmcal-coordinator
spec:
  selector: {app: bpmcal-coordinator}
  ports: [{name: grpc, port: 7400, targetPort: 7400}]
---
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: bpmcal-coordinator
spec:
  serviceName: bpmcal-coordinator
  replicas: 1            # the coordinator is the only writer of its database: never more
  selector: {matchLabels: {app: bpmcal-coordinator}}
  template:
    metadata: {labels: {app: bpmcal-coordinator}}
    spec:
      terminationGracePeriodSeconds: 30
      containers:
        - name: coordinator
          image: bpmcal:latest
          command: ["bpmcal-coordinator", "--db", "/data/bpmcal.db", "--listen", "0.0.0.0:7400"]
          env:
            - {name: BPMCAL_CLIENT_TOKEN, valueFrom: {secretKeyRef: {name: bpmcal-tokens, key: client-token}}}
            - {name: BPMCAL_WORKER_TOKEN, valueFrom: {secretKeyRef: {name: bpmcal-tokens, key: worker-token}}}
          ports: [{containerPort: 7400, name: grpc}]
          readinessProbe: {grpc: {port: 7400}, periodSeconds: 5}   # grpc.health.v1
          livenessProbe: {grpc: {port: 7400}, periodSeconds: 20}
          volumeMounts: [{name: data, mountPath: /data}]
  volumeClaimTemplates:
    - metadata: {name: data}
      spec:
        accessModes: ["ReadWriteOnce"]   # SQLite WAL needs a local (not NFS) file system
        resources: {requests: {storage: 10Gi}}
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: bpmcal-worker
spec:
  replicas: 4
  selector: {matchLabels: {app: bpmcal-worker}}
  template:
    metadata: {labels: {app: bpmcal-worker}}
    spec:
      # SIGTERM first: the worker finishes its job within --drain-seconds or hands it back.
      terminationGracePeriodSeconds: 60
      containers:
        - name: worker
          image: bpmcal:latest
          command: ["sh", "-c", "exec bpmcal-worker --backend cuda --device 0 --id \"$POD_NAME\" --drain-seconds 45"]
          env:
            - {name: BPMCAL_SERVER, value: "bpmcal-coordinator:7400"}
            - {name: POD_NAME, valueFrom: {fieldRef: {fieldPath: metadata.name}}}
            - {name: BPMCAL_WORKER_TOKEN, valueFrom: {secretKeyRef: {name: bpmcal-tokens, key: worker-token}}}
          resources:
            limits: {nvidia.com/gpu: 1}
