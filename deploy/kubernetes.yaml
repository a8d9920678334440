# reachguard on Kubernetes: a Deployment of two replicas and a ClusterIP Service.
#
#   docker build -t reachguard:latest .
#   kubectl apply -f deploy/kubernetes.yaml
#
# gRPC (h2c) and REST (HTTP/1.1: /v1/*, /healthz, /readyz, /metrics) share one
# port, 50051, so the probes below reach the same listener the clients use.
# The configuration is the image's /etc/reachguard/reachguard.toml; anything
# site-specific is overridden with REACHGUARD_* environment variables (every
# key `a.b.c` has REACHGUARD_A_B_C), so no ConfigMap is needed. A REACHGUARD_*
# variable that names no key is a start-up error (e.g. REACHGUARD_LOG_FORMAT
# does not exist; the key is server.log_format).
apiVersion: apps/v1
kind: Deployment
metadata:
  name: reachguard
  labels:
    app.kubernetes.io/name: reachguard
    app.kubernetes.io/component: verifier
spec:
  # Two replicas: a cell controller treats a missing answer as "not verified"
  # and stops the robot, so one pod being rescheduled must not stop the cell.
  replicas: 2
  selector:
    matchLabels:
      app.kubernetes.io/name: reachguard
  strategy:
    # Never go below two ready replicas during a rollout: surge one new pod,
    # wait for it to be ready, then retire an old one.
    type: RollingUpdate
    rollingUpdate:
      maxSurge: 1
      maxUnavailable: 0
  template:
    metadata:
      labels:
        app.kubernetes.io/name: reachguard
        app.kubernetes.io/component: verifier
      annotations:
        # For a Prometheus that discovers pods by annotation.
        prometheus.io/scrape: "true"
        prometheus.io/port: "50051"
        prometheus.io/path: /metrics
    spec:
      # The service talks to nothing in the cluster API.
      automountServiceAccountToken: false
      # Longer than the service's own shutdown grace (10 s after SIGTERM for
      # in-flight requests to finish), so the kubelet does not SIGKILL first.
      terminationGracePeriodSeconds: 20
      securityContext:
        # The image's user (uid/gid 10001). runAsNonRoot needs a numeric uid,
        # which the image sets (USER 10001:10001).
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      affinity:
        # Prefer the two replicas on different nodes, so one node failure
        # does not take both.
        podAntiAffinity:
          preferredDuringSchedulingIgnoredDuringExecution:
            - weight: 100
              podAffinityTerm:
                topologyKey: kubernetes.io/hostname
                labelSelector:
                  matchLabels:
                    app.kubernetes.io/name: reachguard
      containers:
        - name: reachguard
          image: reachguard:latest
          # A locally built image (kind, minikube, a node-local registry):
          # do not try to pull `latest` from a remote registry on every start.
          # Pin a digest or a version tag in production.
          imagePullPolicy: IfNotPresent
          args: ["serve", "--config", "/etc/reachguard/reachguard.toml"]
          ports:
            - name: grpc
              containerPort: 50051
              protocol: TCP
          env:
            # The image sets these two already; repeated here so the manifest
            # states the contract it relies on.
            - name: REACHGUARD_SERVER_LISTEN
              value: "0.0.0.0:50051"
            - name: REACHGUARD_TABLE_PATH
              value: /var/lib/reachguard/tables/puma560-default.rgcells
            # One JSON object per log line, for the cluster's log collector.
            - name: REACHGUARD_SERVER_LOG_FORMAT
              value: json
            # The compute pool: one thread per requested core. Without it the
            # pool sizes itself from the CPUs it sees, which without a CPU
            # limit is every core of the node.
            - name: REACHGUARD_SERVER_WORKER_THREADS
              value: "2"
          resources:
            # cpu 2: the verifier runs on a rayon pool of two threads (above);
            # a verification takes about a millisecond of CPU per request.
            # memory: the default cell table is ~45 MB in memory, the rest is
            # per-request scratch and buffers.
            requests:
              cpu: "2"
              memory: 256Mi
            # No CPU limit on purpose: CFS throttling adds latency spikes of
            # up to a scheduling period (100 ms), as long as the request
            # deadline; the request reserves the cores instead.
            limits:
              memory: 512Mi
          securityContext:
            allowPrivilegeEscalation: false
            capabilities:
              drop: ["ALL"]
            # Read-only root filesystem, and deliberately NO emptyDir over
            # /var/lib/reachguard/tables: the image ships the cell table
            # prebuilt there (`reachguard precompute` at image build time), and
            # a volume mounted on that directory would hide it. The service
            # then only reads the file (loaded in well under a second), and
            # never needs to write. If the table were missing or built for
            # another robot (e.g. REACHGUARD_ROBOT_FILE changed), the service
            # would try to build and save it and stop with an error on this
            # read-only filesystem; for that case mount an emptyDir at another
            # path (say /var/cache/reachguard) and point REACHGUARD_TABLE_PATH
            # into it.
            readOnlyRootFilesystem: true
          # Startup: the cell table is loaded (or, if missing, built: ~5 s on
          # two cores, more on a slow node) before the service is ready; allow
          # up to 60 s (30 × 2 s) before the kubelet restarts the container.
          # A load that failed also keeps /readyz at 503, so this restarts it.
          # Liveness and readiness start only after this probe succeeded.
          startupProbe:
            httpGet:
              path: /readyz
              port: grpc
            periodSeconds: 2
            timeoutSeconds: 2
            failureThreshold: 30
          # Ready: the cell table is loaded and verifications are accepted.
          # Only ready pods receive traffic from the Service.
          readinessProbe:
            httpGet:
              path: /readyz
              port: grpc
            periodSeconds: 5
            timeoutSeconds: 2
            failureThreshold: 2
            successThreshold: 1
          # Alive: the process answers HTTP. The startup probe already gates
          # it, so no extra initial delay is needed; three misses 10 s apart
          # (30 s) before a restart, so a busy moment is not fatal.
          livenessProbe:
            httpGet:
              path: /healthz
              port: grpc
            initialDelaySeconds: 0
            periodSeconds: 10
            timeoutSeconds: 2
            failureThreshold: 3
---
# The Service. gRPC runs over HTTP/2, whose connections are long-lived and
# multiplex every call: a ClusterIP Service balances *connections* (L4,
# kube-proxy), so each client sticks to one pod and the second replica may get
# no load at all. Balance per call (L7, gRPC-aware) instead, with one of:
#   * a headless Service (clusterIP: None) and client-side balancing: the
#     client resolves every pod IP via DNS (gRPC `dns:///` with round_robin);
#   * a service mesh or gRPC-aware proxy (Istio, Linkerd, Envoy) that reads
#     `appProtocol: grpc` and balances requests.
# A headless variant of this Service is sketched at the end of the file.
apiVersion: v1
kind: Service
metadata:
  name: reachguard
  labels:
    app.kubernetes.io/name: reachguard
spec:
  type: ClusterIP
  selector:
    app.kubernetes.io/name: reachguard
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
      protocol: TCP
      # Tells meshes and gateways to speak HTTP/2 gRPC to the pods. (The REST
      # routes on the same port also answer HTTP/2 requests.)
      appProtocol: grpc
# Headless variant for client-side balancing (apply instead of, or beside,
# the Service above under another name):
#
# apiVersion: v1
# kind: Service
# metadata:
#   name: reachguard-headless
# spec:
#   clusterIP: None
#   selector:
#     app.kubernetes.io/name: reachguard
#   ports:
#     - name: grpc
#       port: 50051
#       targetPort: grpc
#       appProtocol: grpc
