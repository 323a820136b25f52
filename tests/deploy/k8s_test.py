"""Checks deploy/k8s/bpmcal.yaml against the Kubernetes API schema and the promises made.

Schema: every object is deserialised into the typed models of Debian's python3-kubernetes
(API 1.22) and serialised back; a misspelt or misplaced field is dropped on the way and shows
up as a difference. Fields newer than 1.22 are listed in NEWER_THAN_CLIENT (the gRPC probe,
GA in Kubernetes 1.27) and checked by hand instead.
Promises (deploy/README.md): one coordinator replica with a volume for the database, gRPC
probes, requests and limits on every container, non-root + read-only root fs + drop ALL,
worker probes, and a worker id from the pod name (downward API) of a StatefulSet.
Usage: k8s_test.py MANIFEST. Exit 77 (ctest SKIP) if python3-kubernetes is missing.
"""
import copy
import sys

import yaml

try:
    from kubernetes import client
except ImportError:
    print("SKIP: python3-kubernetes not installed")
    sys.exit(77)

KINDS = {("v1", "Service"): "V1Service", ("apps/v1", "StatefulSet"): "V1StatefulSet"}
# Probe handlers the 1.22 client does not know: {path in the probe: required keys}.
NEWER_THAN_CLIENT = {"grpc": {"port"}}

failures = []


def check(cond, what):
    if not cond:
        failures.append(what)


def strip_newer(obj, path, removed):
    """Removes the probe fields newer than the client, recording them for a manual check."""
    if isinstance(obj, dict):
        for key in list(obj):
            if key.endswith("Probe") and isinstance(obj[key], dict):
                for newer, required in NEWER_THAN_CLIENT.items():
                    if newer in obj[key]:
                        value = obj[key].pop(newer)
                        removed.append((f"{path}.{key}.{newer}", value, required))
            strip_newer(obj[key], f"{path}.{key}", removed)
    elif isinstance(obj, list):
        for i, item in enumerate(obj):
            strip_newer(item, f"{path}[{i}]", removed)


def normalise(obj):
    """Like the API server: quantities and ports as strings compare equal to their values."""
    if isinstance(obj, dict):
        return {k: normalise(v) for k, v in obj.items() if v is not None}
    if isinstance(obj, list):
        return [normalise(v) for v in obj]
    return obj


def diff(a, b, path=""):
    if isinstance(a, dict) and isinstance(b, dict):
        out = []
        for k in set(a) | set(b):
            if k not in b:
                out.append(f"{path}.{k}: unknown to the API schema")
            elif k not in a:
                out.append(f"{path}.{k}: added by the schema")
            else:
                out += diff(a[k], b[k], f"{path}.{k}")
        return out
    if isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        return [d for i, (x, y) in enumerate(zip(a, b)) for d in diff(x, y, f"{path}[{i}]")]
    return [] if a == b or str(a) == str(b) else [f"{path}: {a!r} became {b!r}"]


class FakeResponse:
    def __init__(self, data):
        self.data = data


def schema_roundtrip(doc):
    import json
    kind = KINDS.get((doc.get("apiVersion"), doc.get("kind")))
    check(kind is not None, f"unexpected kind {doc.get('apiVersion')}/{doc.get('kind')}")
    if kind is None:
        return
    name = doc["metadata"]["name"]
    stripped = copy.deepcopy(doc)
    removed = []
    strip_newer(stripped, f"{doc['kind']}/{name}", removed)
    for where, value, required in removed:
        check(isinstance(value, dict) and required <= set(value) and
              set(value) <= {"port", "service"}, f"{where}: bad gRPC probe {value!r}")
    api = client.ApiClient()
    try:
        model = api.deserialize(FakeResponse(json.dumps(stripped)), kind)
    except (ValueError, TypeError) as e:  # required field missing or wrong type
        check(False, f"{doc['kind']}/{name}: {e}")
        return
    back = api.sanitize_for_serialization(model)
    for d in diff(normalise(stripped), normalise(back), f"{doc['kind']}/{name}"):
        check(False, d)


def containers(doc):
    return doc["spec"]["template"]["spec"]["containers"]


def main():
    docs = [d for d in yaml.safe_load_all(open(sys.argv[1])) if d]
    for doc in docs:
        schema_roundtrip(doc)
    sets = {d["metadata"]["name"]: d for d in docs if d["kind"] == "StatefulSet"}
    services = {d["metadata"]["name"] for d in docs if d["kind"] == "Service"}
    check({"bpmcal-coordinator", "bpmcal-worker", "bpmcal-worker-gpu"} <= set(sets),
          f"StatefulSets: {sorted(sets)}")
    coord = sets["bpmcal-coordinator"]
    check(coord["spec"]["replicas"] == 1, "coordinator replicas must be 1 (one DB writer)")
    check(coord["spec"]["volumeClaimTemplates"][0]["metadata"]["name"] == "data", "DB volume")
    c = containers(coord)[0]
    check(any(a.startswith("--db=/data/") for a in c["args"]), "coordinator --db on the volume")
    for probe in ("readinessProbe", "livenessProbe"):
        check(c.get(probe, {}).get("grpc", {}).get("port") == 7400, f"coordinator {probe}: gRPC 7400")
    env = {e["name"]: e for e in c["env"]}
    for token in ("BPMCAL_CLIENT_TOKEN", "BPMCAL_WORKER_TOKEN"):
        check("secretKeyRef" in env.get(token, {}).get("valueFrom", {}), f"{token} from a Secret")
    vols = {v["name"]: v for v in coord["spec"]["template"]["spec"]["volumes"]}
    check(vols.get("tls", {}).get("secret", {}).get("optional") is True, "optional TLS secret")

    for name, sset in sets.items():
        pod = sset["spec"]["template"]["spec"]
        check(sset["spec"]["serviceName"] in services, f"{name}: serviceName has no Service")
        check(pod.get("securityContext", {}).get("runAsNonRoot") is True, f"{name}: runAsNonRoot")
        check(pod.get("automountServiceAccountToken") is False, f"{name}: no API token")
        for c in containers(sset):
            sc = c.get("securityContext", {})
            check(sc.get("readOnlyRootFilesystem") is True, f"{name}: readOnlyRootFilesystem")
            check(sc.get("allowPrivilegeEscalation") is False, f"{name}: allowPrivilegeEscalation")
            check(sc.get("capabilities", {}).get("drop") == ["ALL"], f"{name}: drop ALL")
            res = c.get("resources", {})
            for part in ("requests", "limits"):
                check({"cpu", "memory"} <= set(res.get(part, {})), f"{name}: {part} cpu+memory")
            check("livenessProbe" in c and "readinessProbe" in c, f"{name}: probes")
        if name.startswith("bpmcal-worker"):
            c = containers(sset)[0]
            env = {e["name"]: e for e in c["env"]}
            check(env.get("POD_NAME", {}).get("valueFrom", {}).get("fieldRef", {})
                  .get("fieldPath") == "metadata.name", f"{name}: POD_NAME from the downward API")
            check("--id=$(POD_NAME)" in c["args"], f"{name}: --id=$(POD_NAME)")
            check(c["livenessProbe"].get("httpGet", {}).get("path") == "/metrics",
                  f"{name}: liveness on /metrics")
            threads = [a for a in c["args"] if a.startswith("--threads=")]
            check(threads and int(threads[0].split("=")[1]) ==
                  int(str(c["resources"]["limits"]["cpu"])), f"{name}: --threads = cpu limit")
    gpu = sets["bpmcal-worker-gpu"]
    check(containers(gpu)[0]["resources"]["limits"].get("nvidia.com/gpu") == 1, "GPU limit 1")
    check(gpu["spec"]["replicas"] == 0, "GPU workers off until the CUDA backend exists")
    check("--backend=cpu" in containers(sets["bpmcal-worker"])[0]["args"], "CPU workers")

    for f in failures:
        print("FAIL:", f)
    if failures:
        return 1
    print(f"PASS: {len(docs)} objects match the API schema and the promised fields")
    return 0


if __name__ == "__main__":
    sys.exit(main())
