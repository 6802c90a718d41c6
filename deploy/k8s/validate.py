#!/usr/bin/env python3
"""Validates deploy/k8s/paper-job.yaml against the Kubernetes API's own models (issue 28 § 4).

No cluster is contacted. The file is deserialised into the official Python client's V1Job
model (the `kubernetes` package from PyPI, generated from the Kubernetes OpenAPI schema) and
serialised back: a misspelt or misplaced field is dropped by the model and shows up as a
difference, a wrongly typed one raises. Then the Indexed Job's own rules are checked: the shard
count in the command equals `completions`, each pod's shard index is JOB_COMPLETION_INDEX,
per-index retries need restartPolicy Never, and the output directory is on the mounted volume.

usage: python3 deploy/k8s/validate.py [deploy/k8s/paper-job.yaml]
"""
import re
import sys

import yaml
from kubernetes.client import ApiClient


def fail(why):
    sys.exit(f"paper-job.yaml: {why}")


def differences(original, roundtrip, path=""):
    """Paths present in `original` but missing or different after the model's round trip."""
    if isinstance(original, dict):
        if not isinstance(roundtrip, dict):
            return [path or "/"]
        out = []
        for k, v in original.items():
            if k not in roundtrip:
                out.append(f"{path}/{k} (not a field of the model)")
            else:
                out += differences(v, roundtrip[k], f"{path}/{k}")
        return out
    if isinstance(original, list):
        if not isinstance(roundtrip, list) or len(original) != len(roundtrip):
            return [path]
        return [d for i, (a, b) in enumerate(zip(original, roundtrip)) for d in differences(a, b, f"{path}[{i}]")]
    return [] if original == roundtrip else [f"{path}: {original!r} became {roundtrip!r}"]


def main():
    path = sys.argv[1] if len(sys.argv) > 1 else "deploy/k8s/paper-job.yaml"
    with open(path) as f:
        docs = [d for d in yaml.safe_load_all(f) if d is not None]
    if len(docs) != 1:
        fail(f"expected one document, found {len(docs)}")
    doc = docs[0]
    if (doc.get("apiVersion"), doc.get("kind")) != ("batch/v1", "Job"):
        fail("not a batch/v1 Job")
    client = ApiClient()
    # The client's own deserialiser (what it applies to API server responses).
    job = client._ApiClient__deserialize(doc, "V1Job")
    back = client.sanitize_for_serialization(job)
    diff = differences(doc, back)
    if diff:
        fail("fields the Kubernetes model does not have or changed:\n  " + "\n  ".join(diff))

    spec = job.spec
    if spec.completion_mode != "Indexed":
        fail("completionMode must be Indexed (each pod's index is its shard)")
    if not spec.completions or spec.completions < 1:
        fail("completions must be ≥ 1")
    if spec.parallelism is not None and spec.parallelism > spec.completions:
        fail(f"parallelism {spec.parallelism} > completions {spec.completions}")
    pod = spec.template.spec
    if spec.backoff_limit_per_index is not None and pod.restart_policy != "Never":
        fail("backoffLimitPerIndex needs restartPolicy: Never")
    [container] = pod.containers
    command = " ".join((container.command or []) + (container.args or []))
    shard = re.search(r'--shard\s+"?\$\{JOB_COMPLETION_INDEX\}/(\d+)"?', command)
    if not shard:
        fail("the command must pass --shard ${JOB_COMPLETION_INDEX}/N")
    if int(shard.group(1)) != spec.completions:
        fail(f"--shard …/{shard.group(1)} but completions = {spec.completions}: shards would be lost or doubled")
    out = re.search(r'--out\s+"?([^"\s]+)', command)
    mounts = [m.mount_path for m in container.volume_mounts or []]
    if not out or not any(out.group(1).startswith(m.rstrip("/") + "/") for m in mounts):
        fail(f"--out {out.group(1) if out else '?'} is not on a mounted volume ({mounts})")
    if "JOB_COMPLETION_INDEX" not in out.group(1):
        fail("--out must differ per index (shard directories are disjoint)")
    print(
        f"{path}: a valid batch/v1 Job for the Kubernetes client's V1Job model; Indexed, "
        f"{spec.completions} completions = --shard …/{shard.group(1)}, parallelism {spec.parallelism}, "
        f"backoffLimitPerIndex {spec.backoff_limit_per_index}, output on {mounts}"
    )


if __name__ == "__main__":
    main()
