# smpc on Kubernetes: replicas of `smpc serve` (the image of deploy/Dockerfile), probed on
# /healthz, behind a Service; the API keys as a Secret mounted at /etc/smpc.
#
# Sessions live in a replica's memory, so a fleet must keep talking to the replica that holds
# it. Each pod takes its own name as its replica tag (it begins the pod's session ids), and
# the balancer in front routes /v1/fleets/<tag>-... to that pod as deploy/haproxy.cfg does
# (a StatefulSet gives stable names smpc-0, smpc-1, ... and the headless Service below one
# DNS name per pod). A pod that is lost takes its sessions with it; the clients create their
# fleets again (src/service/remote.rs) and go on.
apiVersion: v1
kind: Secret
metadata:
  name: smpc-api-keys
type: Opaque
stringData:
  api-keys: |
    # one key a line; replace before applying
    change-me
---
apiVersion: v1
kind: Service
metadata:
  name: smpc
spec:
  clusterIP: None   # headless: smpc-0.smpc, smpc-1.smpc, ... for the balancer
  selector:
    app: smpc
  ports:
    - name: http
      port: 8080
      targetPort: 8080
---
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: smpc
spec:
  serviceName: smpc
  replicas: 2
  selector:
    matchLabels:
      app: smpc
  template:
    metadata:
      labels:
        app: smpc
    spec:
      containers:
        - name: smpc
          image: smpc:latest
          imagePullPolicy: IfNotPresent
          env:
            - name: POD_NAME
              valueFrom:
                fieldRef:
                  fieldPath: metadata.name
          # the tag must be lower-case letters and digits: smpc-0 -> smpc0
          command: ["/bin/sh", "-c"]
          args:
            - exec /usr/local/bin/smpc serve --addr 0.0.0.0:8080
              --api-key-file /etc/smpc/api-keys
              --replica-tag "$(echo "$POD_NAME" | tr -d -- '-')"
          ports:
            - containerPort: 8080
              name: http
          readinessProbe:
            httpGet: {path: /healthz, port: http}
            periodSeconds: 2
            failureThreshold: 2
          livenessProbe:
            httpGet: {path: /healthz, port: http}
            initialDelaySeconds: 2
            periodSeconds: 5
            failureThreshold: 3
          resources:
            requests: {cpu: "1", memory: 256Mi}
            limits: {memory: 1Gi}
          volumeMounts:
            - name: api-keys
              mountPath: /etc/smpc
              readOnly: true
      volumes:
        - name: api-keys
          secret:
            secretName: smpc-api-keys
