"""Check the scheduler files of docs/cluster.md without a scheduler.

- tofu-bench.slurm: `bash -n` (syntax), and its #SBATCH lines are options sbatch knows.
- tofu-bench-job.yaml: parsed as YAML and walked against the Kubernetes batch/v1 Job schema as the
  official Python client encodes it (kubernetes.client.models: every key must be a field of its
  object, every value of the field's type, required fields present), plus what an Indexed Job of
  tofu needs: completionMode Indexed, `--shard "${JOB_COMPLETION_INDEX}/N"` with N = completions,
  and restartPolicy Never (which backoffLimitPerIndex requires).

Needs PyYAML and the `kubernetes` package (pip install pyyaml kubernetes). Exit 0 when both files
pass; one line per problem otherwise. Run: python3 docs/cluster/check.py
"""
import re
import subprocess
import sys
from pathlib import Path

import yaml
from kubernetes import client

here = Path(__file__).resolve().parent
problems = []

# --- Slurm --------------------------------------------------------------------------------------
slurm = here / "tofu-bench.slurm"
r = subprocess.run(["bash", "-n", str(slurm)], capture_output=True, text=True)
if r.returncode != 0:
    problems.append(f"{slurm.name}: bash -n: {r.stderr.strip()}")
KNOWN_SBATCH = {"job-name", "cpus-per-task", "mem", "time", "requeue", "output", "array",
                "partition", "error", "nodes", "ntasks"}
for i, line in enumerate(slurm.read_text().splitlines(), 1):
    m = re.match(r"#SBATCH\s+--([a-z-]+)(=.*)?$", line)
    if line.startswith("#SBATCH") and (not m or m.group(1) not in KNOWN_SBATCH):
        problems.append(f"{slurm.name}:{i}: not a known sbatch option: {line}")
if "--shard \"${SLURM_ARRAY_TASK_ID}/${count}\"" not in slurm.read_text():
    problems.append(f"{slurm.name}: the shard is not SLURM_ARRAY_TASK_ID/count")

# --- Kubernetes ---------------------------------------------------------------------------------
PRIMITIVE = {"str": str, "int": int, "bool": bool, "float": (int, float), "object": object}


def check(value, type_name, path):
    """Check `value` against the client's type string `type_name` (e.g. 'List[V1Container]')."""
    if type_name.lower().startswith("list["):
        if not isinstance(value, list):
            problems.append(f"{path}: expected a list")
            return
        for k, v in enumerate(value):
            check(v, type_name[5:-1], f"{path}[{k}]")
        return
    if type_name.lower().startswith(("dict(", "dict[")):
        if not isinstance(value, dict):
            problems.append(f"{path}: expected a mapping")
            return
        inner = type_name[5:-1].split(", ", 1)[1]
        for k, v in value.items():
            check(v, inner, f"{path}.{k}")
        return
    if type_name in PRIMITIVE:
        if type_name == "str" and isinstance(value, (int, float)) and path.endswith(("cpu", "memory")):
            return  # quantities may be numbers
        if not isinstance(value, PRIMITIVE[type_name]) or (type_name == "int" and isinstance(value, bool)):
            problems.append(f"{path}: expected {type_name}, got {type(value).__name__}")
        return
    model = getattr(client.models, type_name)
    if not isinstance(value, dict):
        problems.append(f"{path}: expected a {type_name} mapping")
        return
    by_key = {json_key: attr for attr, json_key in model.attribute_map.items()}
    for key, v in value.items():
        if key not in by_key:
            problems.append(f"{path}.{key}: not a field of {type_name}")
            continue
        check(v, model.openapi_types[by_key[key]], f"{path}.{key}")


job_path = here / "tofu-bench-job.yaml"
job = yaml.safe_load(job_path.read_text())
check(job, "V1Job", "job")
try:  # the client's own constructors enforce the required fields
    client.ApiClient()._ApiClient__deserialize(job, "V1Job")
except (ValueError, TypeError) as e:
    problems.append(f"{job_path.name}: {' '.join(str(e).split())}")
if job.get("apiVersion") != "batch/v1" or job.get("kind") != "Job":
    problems.append(f"{job_path.name}: not a batch/v1 Job")
spec = job.get("spec", {})
if spec.get("completionMode") != "Indexed":
    problems.append(f"{job_path.name}: completionMode is not Indexed")
pod = spec.get("template", {}).get("spec", {})
if "backoffLimitPerIndex" in spec and pod.get("restartPolicy") != "Never":
    problems.append(f"{job_path.name}: backoffLimitPerIndex needs restartPolicy Never")
command = " ".join(" ".join(c.get("args", []) + c.get("command", [])) for c in pod.get("containers", []))
m = re.search(r'--shard "\$\{JOB_COMPLETION_INDEX\}/(\d+)"', command)
if not m:
    problems.append(f"{job_path.name}: no --shard \"${{JOB_COMPLETION_INDEX}}/N\" in the command")
elif int(m.group(1)) != spec.get("completions"):
    problems.append(f"{job_path.name}: --shard .../{m.group(1)} but completions {spec.get('completions')}")

for p in problems:
    print(p)
print(f"docs/cluster: {'ok' if not problems else f'{len(problems)} problem(s)'}")
sys.exit(1 if problems else 0)
