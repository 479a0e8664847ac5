# The shared token. An example only: not listed in kustomization.yaml, so that a placeholder is
# never applied by accident. Either create the Secret directly:
#   kubectl create secret generic cafesim-token --from-literal=token="$(openssl rand -hex 32)"
# or copy this file out of the repository, put a random value in it and apply the copy:
#   openssl rand -hex 32
#   kubectl apply -f my-cafesim-token.yaml
# Anyone who can read Secrets in the namespace can read the token: restrict that with RBAC.
apiVersion: v1
kind: Secret
metadata:
  name: cafesim-token
  labels:
    app.kubernetes.io/part-of: cafesim
type: Opaque
stringData:
  token: REPLACE-WITH-THE-OUTPUT-OF-openssl-rand-hex-32
