# bpmcal on Kubernetes (>= 1.24: gRPC probes). The coordinator is a single-replica StatefulSet
# owning the SQLite database on a persistent volume; CPU workers are a StatefulSet, so each
# worker's id is its pod name (bpmcal-worker-0, -1, ...), stable across restarts.
#   kubectl create secret generic bpmcal-tokens \
#     --from-literal=client-token=$(openssl rand -hex 32) \
#     --from-literal=worker-token=$(openssl rand -hex 32)
#   kubectl create secret tls bpmcal-tls --cert=server.pem --key=server.key   # TLS, optional
#   kubectl create configmap bpmcal-ca --from-file=ca.pem                     # TLS, optional
#   kubectl apply -f deploy/k8s/bpmcal.yaml
# TLS: uncomment the --tls-* lines below (docs/service.md "TLS" makes the CA and certificate;
# the certificate must name bpmcal-coordinator).
# GPU workers: the bpmcal-worker-gpu StatefulSet has replicas 0 because this build's worker
# has no CUDA backend (it would exit 2 and crash-loop); scale it up once it has one.
# The image: deploy/container/Containerfile (runs as uid 10001, binaries in /usr/local/bin).
apiVersion: v1
kind: Service
metadata:
  name: bpmcal-coordinator
  labels: {app: bpmcal-coordinator}
spec:
  selector: {app: bpmcal-coordinator}
  ports:
    - {name: grpc, port: 7400, targetPort: grpc}
    - {name: metrics, port: 9740, targetPort: metrics}
---
# Headless services: the StatefulSets' network identity (and Prometheus discovery).
apiVersion: v1
kind: Service
metadata:
  name: bpmcal-worker
  labels: {app: bpmcal-worker}
spec:
  clusterIP: None
  selector: {app: bpmcal-worker}
  ports: [{name: metrics, port: 9741, targetPort: metrics}]
---
apiVersion: v1
kind: Service
metadata:
  name: bpmcal-worker-gpu
  labels: {app: bpmcal-worker-gpu}
spec:
  clusterIP: None
  selector: {app: bpmcal-worker-gpu}
  ports: [{name: metrics, port: 9741, targetPort: metrics}]
---
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: bpmcal-coordinator
  labels: {app: bpmcal-coordinator}
spec:
  serviceName: bpmcal-coordinator
  replicas: 1            # the coordinator is the only writer of its database: never more
  selector: {matchLabels: {app: bpmcal-coordinator}}
  template:
    metadata:
      labels: {app: bpmcal-coordinator}
      annotations: {prometheus.io/scrape: "true", prometheus.io/port: "9740"}
    spec:
      terminationGracePeriodSeconds: 30   # the coordinator drains RPCs for 10 s at SIGTERM
      automountServiceAccountToken: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001                     # the volume is writable by the coordinator
        seccompProfile: {type: RuntimeDefault}
      containers:
        - name: coordinator
          image: bpmcal:latest
          command: ["bpmcal-coordinator"]
          args:
            - --db=/data/bpmcal.db
            - --listen=0.0.0.0:7400
            - --metrics-listen=0.0.0.0:9740
            # - --tls-cert=/etc/bpmcal/tls/tls.crt
            # - --tls-key=/etc/bpmcal/tls/tls.key
          env:
            - {name: BPMCAL_CLIENT_TOKEN, valueFrom: {secretKeyRef: {name: bpmcal-tokens, key: client-token}}}
            - {name: BPMCAL_WORKER_TOKEN, valueFrom: {secretKeyRef: {name: bpmcal-tokens, key: worker-token}}}
          ports:
            - {name: grpc, containerPort: 7400}
            - {name: metrics, containerPort: 9740}
          # grpc.health.v1 of the coordinator (also over TLS: the kubelet does not verify).
          startupProbe: {grpc: {port: 7400}, periodSeconds: 2, failureThreshold: 60}
          readinessProbe: {grpc: {port: 7400}, periodSeconds: 5}
          livenessProbe: {grpc: {port: 7400}, periodSeconds: 20, failureThreshold: 3}
          resources:
            requests: {cpu: 500m, memory: 512Mi}
            limits: {cpu: "2", memory: 2Gi}
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
          volumeMounts:
            - {name: data, mountPath: /data}
            - {name: tmp, mountPath: /tmp}
            - {name: tls, mountPath: /etc/bpmcal/tls, readOnly: true}
      volumes:
        - {name: tmp, emptyDir: {medium: Memory, sizeLimit: 64Mi}}
        - name: tls
          secret: {secretName: bpmcal-tls, optional: true, defaultMode: 0400}
  volumeClaimTemplates:
    - metadata: {name: data}
      spec:
        accessModes: ["ReadWriteOnce"]   # SQLite WAL needs a local (not NFS) file system
        resources: {requests: {storage: 10Gi}}
---
# CPU workers. The id is the pod name (downward API), stable for a StatefulSet ordinal.
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: bpmcal-worker
  labels: {app: bpmcal-worker}
spec:
  serviceName: bpmcal-worker
  replicas: 2
  podManagementPolicy: Parallel         # workers are independent; start them all at once
  selector: {matchLabels: {app: bpmcal-worker}}
  template:
    metadata:
      labels: {app: bpmcal-worker}
      annotations: {prometheus.io/scrape: "true", prometheus.io/port: "9741"}
    spec:
      # SIGTERM first: the worker finishes its job within --drain-seconds or hands it back.
      terminationGracePeriodSeconds: 60
      automountServiceAccountToken: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        seccompProfile: {type: RuntimeDefault}
      containers:
        - name: worker
          image: bpmcal:latest
          command: ["bpmcal-worker"]
          args: ["--backend=cpu", "--id=$(POD_NAME)", "--threads=4", "--drain-seconds=45",
                 "--metrics-listen=0.0.0.0:9741"]
                 # TLS: "--tls-ca=/etc/bpmcal/ca/ca.pem"
          env:
            - {name: POD_NAME, valueFrom: {fieldRef: {fieldPath: metadata.name}}}
            - {name: BPMCAL_SERVER, value: "bpmcal-coordinator:7400"}
            - {name: BPMCAL_WORKER_TOKEN, valueFrom: {secretKeyRef: {name: bpmcal-tokens, key: worker-token}}}
          ports:
            - {name: metrics, containerPort: 9741}
          # The worker serves no RPCs: it is alive and ready while its metrics endpoint answers
          # (the accept thread runs in the worker process; a wedged or dead process stops it).
          readinessProbe: {httpGet: {path: /metrics, port: metrics}, periodSeconds: 10}
          livenessProbe: {httpGet: {path: /metrics, port: metrics}, periodSeconds: 30, failureThreshold: 3}
          resources:
            requests: {cpu: "4", memory: 1Gi}
            limits: {cpu: "4", memory: 4Gi}
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
          volumeMounts:
            - {name: tmp, mountPath: /tmp}
            - {name: ca, mountPath: /etc/bpmcal/ca, readOnly: true}
      volumes:
        - {name: tmp, emptyDir: {medium: Memory, sizeLimit: 64Mi}}
        - name: ca
          configMap: {name: bpmcal-ca, optional: true}
---
# GPU workers, one GPU each: replicas 0 until the worker has a CUDA backend (see the top).
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: bpmcal-worker-gpu
  labels: {app: bpmcal-worker-gpu}
spec:
  serviceName: bpmcal-worker-gpu
  replicas: 0
  podManagementPolicy: Parallel
  selector: {matchLabels: {app: bpmcal-worker-gpu}}
  template:
    metadata:
      labels: {app: bpmcal-worker-gpu}
      annotations: {prometheus.io/scrape: "true", prometheus.io/port: "9741"}
    spec:
      terminationGracePeriodSeconds: 60
      automountServiceAccountToken: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        seccompProfile: {type: RuntimeDefault}
      containers:
        - name: worker
          image: bpmcal:latest
          command: ["bpmcal-worker"]
          # The device plugin exposes the one allocated GPU as device 0.
          args: ["--backend=cuda", "--device=0", "--id=$(POD_NAME)", "--threads=2",
                 "--drain-seconds=45", "--metrics-listen=0.0.0.0:9741"]
          env:
            - {name: POD_NAME, valueFrom: {fieldRef: {fieldPath: metadata.name}}}
            - {name: BPMCAL_SERVER, value: "bpmcal-coordinator:7400"}
            - {name: BPMCAL_WORKER_TOKEN, valueFrom: {secretKeyRef: {name: bpmcal-tokens, key: worker-token}}}
          ports:
            - {name: metrics, containerPort: 9741}
          readinessProbe: {httpGet: {path: /metrics, port: metrics}, periodSeconds: 10}
          livenessProbe: {httpGet: {path: /metrics, port: metrics}, periodSeconds: 30, failureThreshold: 3}
          resources:
            requests: {cpu: "2", memory: 2Gi, nvidia.com/gpu: 1}
            limits: {cpu: "2", memory: 8Gi, nvidia.com/gpu: 1}
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
          volumeMounts:
            - {name: tmp, mountPath: /tmp}
      volumes:
        - {name: tmp, emptyDir: {medium: Memory, sizeLimit: 64Mi}}
