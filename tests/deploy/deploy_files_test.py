#!/usr/bin/python3
"""Static checks of deploy/ (no Docker engine or Kubernetes cluster here).

  deploy_files_test.py SOURCE_DIR [BUILD_DIR]

- every YAML file (compose, Kubernetes, configs) parses;
- the Dockerfile's build stage installs dependencies with exactly the command
  CI runs (.ci/run -> scripts/test.sh -> deploy/install-deps.sh), its runtime
  stage with `install-deps.sh --runtime` and nothing else, runs as a non-root
  user, uses exec-form ENTRYPOINT/CMD and a locomem-probe HEALTHCHECK;
- compose and the Kubernetes manifests have the required shape, the compose
  profile `scaled` and the Kubernetes overlay deploy/k8s/scaled included
  (scaled_files.py);
- the systemd units carry the hardening options and pass systemd-analyze verify;
- the flags used in the units/Dockerfile/compose/manifests are accepted by the
  built binaries (`--help`), when those are built;
- the .deb's Depends (CPackConfig.cmake) equal install-deps.sh --runtime.
"""
import glob
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import unittest

import yaml

SRC = os.path.abspath(sys.argv[1]) if len(sys.argv) > 1 else os.getcwd()
BUILD = os.path.abspath(sys.argv[2]) if len(sys.argv) > 2 else ""
DEPLOY = os.path.join(SRC, "deploy")


def read(path):
    with open(os.path.join(SRC, path), encoding="utf-8") as f:
        return f.read()


def runtime_packages():
    out = subprocess.run(["bash", os.path.join(DEPLOY, "install-deps.sh"), "--list-runtime"],
                         check=True, capture_output=True, text=True).stdout
    return out.split()


def dockerfile_stages():
    """[(name, base, [instructions])] with continuation lines joined."""
    text = read("deploy/Dockerfile")
    text = re.sub(r"\\\n", " ", text)
    stages = []
    for line in text.splitlines():
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        word, _, rest = line.partition(" ")
        word = word.upper()
        if word == "FROM":
            m = re.match(r"(\S+)(?:\s+AS\s+(\S+))?", rest, re.I)
            stages.append((m.group(2) or "", m.group(1), []))
        else:
            stages[-1][2].append((word, rest.strip()))
    return stages


def ci_install_command():
    """The install-deps.sh invocation CI makes, following .ci/run's exec chain."""
    seen = set()
    script = ".ci/run"
    while script not in seen:
        seen.add(script)
        for line in read(script).splitlines():
            line = line.split("#", 1)[0].strip()
            if "install-deps.sh" in line:
                return shlex.split(line)
            m = re.match(r"(?:exec\s+)?(?:bash\s+)?\.?/?([\w./-]+\.sh)\b", line)
            if m and os.path.exists(os.path.join(SRC, m.group(1))):
                script = m.group(1)
                break
        else:
            break
    raise AssertionError("no install-deps.sh call reachable from .ci/run")


def normalise_install(argv):
    """['./deploy/install-deps.sh', '--build'] -> ('deploy/install-deps.sh', ('--build',))."""
    i = next(k for k, a in enumerate(argv) if a.endswith("install-deps.sh"))
    args = tuple(a for a in argv[i + 1:] if a not in ("&&", ";"))
    args = args[:next((k for k, a in enumerate(args) if not a.startswith("-")), len(args))]
    return os.path.normpath(argv[i]).lstrip("./"), args or ("build",)


class YamlFiles(unittest.TestCase):
    def test_every_yaml_parses(self):
        files = glob.glob(os.path.join(DEPLOY, "**", "*.y*ml"), recursive=True)
        files += glob.glob(os.path.join(SRC, "config", "*.yaml"))
        self.assertGreaterEqual(len(files), 7, files)
        for path in files:
            with open(path, encoding="utf-8") as f:
                docs = [d for d in yaml.safe_load_all(f) if d is not None]
            self.assertTrue(docs, f"{path} is empty")


class Dockerfile(unittest.TestCase):
    def setUp(self):
        self.stages = dockerfile_stages()
        self.by_name = {name: (base, ins) for name, base, ins in self.stages}

    def test_build_stage_uses_the_ci_dependency_script(self):
        base, ins = self.by_name["build"]
        self.assertEqual(base, "debian:bookworm")
        runs = [r for w, r in ins if w == "RUN" and "install-deps.sh" in r]
        self.assertEqual(len(runs), 1, runs)
        docker_call = normalise_install(shlex.split(runs[0]))
        self.assertEqual(docker_call, normalise_install(ci_install_command()))
        self.assertTrue(any(w == "RUN" and "cmake --install" in r for w, r in ins))
        self.assertTrue(any(w == "COPY" and "install-deps.sh" in r for w, r in ins))

    def test_runtime_stage_installs_exactly_the_runtime_packages(self):
        base, ins = self.by_name["runtime"]
        self.assertEqual(base, "debian:bookworm-slim")
        runs = [r for w, r in ins if w == "RUN"]
        calls = [normalise_install(shlex.split(r)) for r in runs if "install-deps.sh" in r]
        self.assertEqual(calls, [("tmp/install-deps.sh", ("--runtime",))])
        for _, _, stage_ins in self.stages[1:]:
            for w, r in stage_ins:
                self.assertFalse(w == "RUN" and re.search(r"apt(-get)?\s+install", r),
                                 f"runtime stages must install packages only via install-deps.sh --runtime: {r}")
        pkgs = runtime_packages()
        self.assertIn("libgrpc++1.51", pkgs)
        self.assertFalse([p for p in pkgs if p.endswith("-dev")], "no -dev package at runtime")

    def test_final_stages_are_non_root_exec_form_with_probe_healthcheck(self):
        for target, binary in (("memory", "locomem-memory"), ("prediction", "locomem-prediction")):
            base, ins = self.by_name[target]
            self.assertEqual(base, "runtime")
            user = [r for w, r in self.by_name["runtime"][1] + ins if w == "USER"]
            self.assertTrue(user and user[-1].split(":")[0] not in ("0", "root"), user)
            entry = [r for w, r in ins if w == "ENTRYPOINT"]
            self.assertEqual(json.loads(entry[-1]), [f"/usr/bin/{binary}"])
            cmd = json.loads([r for w, r in ins if w == "CMD"][-1])
            self.assertIsInstance(cmd, list)
            hc = [r for w, r in ins if w == "HEALTHCHECK"][-1]
            probe = json.loads(hc[hc.index("CMD") + 3:].strip())
            self.assertEqual(probe[0], "/usr/bin/locomem-probe")


class Compose(unittest.TestCase):
    def setUp(self):
        with open(os.path.join(DEPLOY, "compose.yaml"), encoding="utf-8") as f:
            self.doc = yaml.safe_load(f)
        self.services = self.doc["services"]

    def test_memory_with_volume_and_probe(self):
        mem = self.services["memory"]
        self.assertTrue(any(v.endswith(":/var/lib/locomem") for v in mem["volumes"]))
        self.assertIn(mem["volumes"][0].split(":")[0], self.doc["volumes"])
        self.assertEqual(mem["healthcheck"]["test"][:2], ["CMD", "/usr/bin/locomem-probe"])
        self.assertEqual(mem["build"]["target"], "memory")

    def test_prediction_uses_remote_memory_when_healthy_and_llm_from_env(self):
        pred = self.services["prediction"]
        cmd = pred["command"]
        self.assertEqual(cmd[cmd.index("--memory") + 1], "memory:50051")
        self.assertIn("0.0.0.0:50051", self.services["memory"]["command"])
        self.assertEqual(pred["depends_on"]["memory"]["condition"], "service_healthy")
        self.assertEqual(pred["healthcheck"]["test"][:2], ["CMD", "/usr/bin/locomem-probe"])
        for key in ("LOCOMEM_LLM_BASE_URL", "LOCOMEM_LLM_MODEL", "LOCOMEM_LLM_API_KEY"):
            self.assertRegex(str(pred["environment"][key]), r"^\$\{" + key, key)


class Kubernetes(unittest.TestCase):
    def setUp(self):
        self.objects = []
        for path in sorted(glob.glob(os.path.join(DEPLOY, "k8s", "*.yaml"))):
            with open(path, encoding="utf-8") as f:
                self.objects += [d for d in yaml.safe_load_all(f) if d]
        self.kinds = {}
        for o in self.objects:
            self.kinds.setdefault(o["kind"], []).append(o)

    def test_required_objects(self):
        for kind in ("StatefulSet", "Deployment", "Service", "ConfigMap", "Secret", "Kustomization"):
            self.assertIn(kind, self.kinds)
        sts = self.kinds["StatefulSet"][0]
        self.assertTrue(sts["spec"]["volumeClaimTemplates"])
        mounts = sts["spec"]["template"]["spec"]["containers"][0]["volumeMounts"]
        self.assertIn({"name": "data", "mountPath": "/var/lib/locomem"}, mounts)
        self.assertEqual(len(self.kinds["Service"]), 2)
        secret = self.kinds["Secret"][0]
        self.assertIn("LOCOMEM_LLM_API_KEY", secret.get("stringData", {}) | secret.get("data", {}))
        kust = self.kinds["Kustomization"][0]
        listed = set(kust["resources"])
        present = {os.path.basename(p) for p in glob.glob(os.path.join(DEPLOY, "k8s", "*.yaml"))}
        self.assertEqual(listed, present - {"kustomization.yaml"})

    def test_probes_security_and_llm_key(self):
        pred = self.kinds["Deployment"][0]["spec"]["template"]["spec"]["containers"][0]
        args = pred["args"]
        self.assertEqual(args[args.index("--memory") + 1], "locomem-memory:50051")
        key = [e for e in pred["env"] if e["name"] == "LOCOMEM_LLM_API_KEY"][0]
        self.assertEqual(key["valueFrom"]["secretKeyRef"]["name"], self.kinds["Secret"][0]["metadata"]["name"])
        for kind in ("StatefulSet", "Deployment"):
            spec = self.kinds[kind][0]["spec"]["template"]["spec"]
            self.assertTrue(spec["securityContext"]["runAsNonRoot"])
            for c in spec["containers"]:
                self.assertFalse(c["securityContext"]["allowPrivilegeEscalation"])
                self.assertTrue(c["securityContext"]["readOnlyRootFilesystem"])
                self.assertIn("grpc", c["readinessProbe"], f"{kind}: gRPC readiness")
                live = c["livenessProbe"]
                self.assertTrue("grpc" in live or "httpGet" in live or
                                live.get("exec", {}).get("command", [""])[0] == "/usr/bin/locomem-probe")


class Systemd(unittest.TestCase):
    REQUIRED = {
        "User": "locomem", "Restart": "on-failure", "StateDirectory": "locomem",
        "NoNewPrivileges": "yes", "ProtectSystem": "strict", "ProtectHome": "yes", "PrivateTmp": "yes",
        "CapabilityBoundingSet": "", "EnvironmentFile": "-/etc/default/locomem",
    }

    def units(self):
        return sorted(glob.glob(os.path.join(DEPLOY, "systemd", "*.service")))

    def test_hardening(self):
        self.assertEqual([os.path.basename(u) for u in self.units()],
                         ["locomem-memory.service", "locomem-prediction.service"])
        for unit in self.units():
            kv = {}
            with open(unit, encoding="utf-8") as f:
                for line in f:
                    if "=" in line and not line.startswith("#"):
                        k, _, v = line.strip().partition("=")
                        kv.setdefault(k, v)
            for k, v in self.REQUIRED.items():
                self.assertEqual(kv.get(k), v, f"{os.path.basename(unit)}: {k}")
            self.assertIn("/var/lib/locomem/", kv["ExecStart"])

    def test_systemd_analyze_verify(self):
        tool = shutil.which("systemd-analyze")
        if not tool:
            self.skipTest("systemd-analyze is not installed")
        with tempfile.TemporaryDirectory() as tmp:
            # The binaries are not installed here: verify everything but ExecStart's path.
            for unit in self.units():
                with open(unit, encoding="utf-8") as f:
                    text = f.read()
                text = re.sub(r"^ExecStart=/usr/bin/\S+", "ExecStart=/usr/bin/true", text, flags=re.M)
                with open(os.path.join(tmp, os.path.basename(unit)), "w", encoding="utf-8") as f:
                    f.write(text)
            r = subprocess.run([tool, "verify"] + sorted(glob.glob(os.path.join(tmp, "*.service"))),
                               capture_output=True, text=True)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            self.assertEqual(r.stderr.strip(), "", r.stderr)


class FlagsMatchBinaries(unittest.TestCase):
    """Flags in every deployment file must be accepted by the real binaries."""

    def flag_uses(self):
        uses = []  # (binary, [flags], where)
        for unit in glob.glob(os.path.join(DEPLOY, "systemd", "*.service")):
            with open(unit, encoding="utf-8") as f:
                lines = f.read().splitlines()
            for line in lines:
                if line.startswith("ExecStart="):
                    argv = shlex.split(line.partition("=")[2])
                    uses.append((os.path.basename(argv[0]), argv[1:], unit))
        for name, _, ins in dockerfile_stages():
            entry = [json.loads(r) for w, r in ins if w == "ENTRYPOINT"]
            cmd = [json.loads(r) for w, r in ins if w == "CMD"]
            if entry and cmd:
                uses.append((os.path.basename(entry[-1][0]), cmd[-1], f"Dockerfile:{name}"))
            for w, r in ins:
                if w == "HEALTHCHECK":
                    probe = json.loads(r[r.index("CMD") + 3:].strip())
                    uses.append(("locomem-probe", probe[1:], f"Dockerfile:{name} HEALTHCHECK"))
        compose = yaml.safe_load(read("deploy/compose.yaml"))
        for svc, spec in compose["services"].items():
            image = spec.get("image", "")
            if not image.startswith("locomem-"):
                continue  # postgres, haproxy
            binary = image.split(":")[0]
            uses.append((binary, spec["command"], f"compose {svc}"))
            uses.append(("locomem-probe", spec["healthcheck"]["test"][2:], f"compose {svc}"))
        manifests = glob.glob(os.path.join(DEPLOY, "k8s", "*.yaml"))
        manifests += glob.glob(os.path.join(DEPLOY, "k8s", "scaled", "*.yaml"))
        for path in manifests:
            with open(path, encoding="utf-8") as f:
                docs = list(yaml.safe_load_all(f))
            for doc in docs:
                if doc and doc.get("kind") in ("StatefulSet", "Deployment"):
                    for c in doc["spec"]["template"]["spec"]["containers"]:
                        if not c["image"].startswith("locomem-"):
                            continue  # the example PostgreSQL
                        binary = "locomem-" + c["image"].split(":")[0].split("locomem-")[-1]
                        uses.append((binary, c["args"], path))
                        for probe in ("livenessProbe", "readinessProbe", "startupProbe"):
                            cmd = c.get(probe, {}).get("exec", {}).get("command")
                            if cmd:
                                uses.append((os.path.basename(cmd[0]), cmd[1:], f"{path} {probe}"))
                if doc and doc.get("kind") == "CronJob":
                    for c in doc["spec"]["jobTemplate"]["spec"]["template"]["spec"]["containers"]:
                        uses.append((os.path.basename(c["command"][0]), c["command"][1:], path))
        return uses

    def test_flags_are_accepted(self):
        if not BUILD:
            self.skipTest("no build directory given")
        paths = {"locomem-memory": "services/memory/locomem-memory",
                 "locomem-prediction": "services/prediction/locomem-prediction",
                 "locomem-probe": "services/probe/locomem-probe",
                 "locomem": "clients/cli/locomem"}
        missing = []
        for binary, argv, where in self.flag_uses():
            exe = os.path.join(BUILD, paths[binary])
            if not os.access(exe, os.X_OK):
                missing.append(binary)
                continue
            cmds = [[exe]]
            if binary == "locomem":  # `locomem memory ... maintain`: every level's own flags
                sub = [a for a in argv if a in ("memory", "maintain")]
                cmds = [[exe] + sub[:i] for i in range(len(sub) + 1)]
            text = ""
            for cmd in cmds:
                help_text = subprocess.run(cmd + ["--help"], capture_output=True, text=True, timeout=30)
                text += help_text.stdout + help_text.stderr
            for flag in [a.split("=")[0] for a in argv if a.startswith("--")]:
                self.assertRegex(text, r"(^|[\s,])" + re.escape(flag) + r"\b", f"{where}: {binary} has no {flag}")
        if missing:
            print(f"note: not built yet, flags unchecked: {sorted(set(missing))}", file=sys.stderr)


class DebianPackage(unittest.TestCase):
    def test_depends_equal_runtime_packages(self):
        cfg = os.path.join(BUILD, "CPackConfig.cmake") if BUILD else ""
        if not cfg or not os.path.exists(cfg):
            self.skipTest("no CPackConfig.cmake in the build directory")
        with open(cfg, encoding="utf-8") as f:
            m = re.search(r'set\(CPACK_DEBIAN_PACKAGE_DEPENDS "([^"]*)"\)', f.read())
        self.assertIsNotNone(m)
        self.assertEqual([p.strip() for p in m.group(1).split(",")], runtime_packages())


from scaled_files import ComposeScaled, KubernetesScaled, ScaledMemoryConfig  # noqa: E402,F401

if __name__ == "__main__":
    unittest.main(argv=[sys.argv[0], "-v"])
