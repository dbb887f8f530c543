"""Static checks of the scaled-out deployment files (imported by deploy_files_test.py).

- compose profile `scaled`: PostgreSQL, two memory replicas over its DSN (the
  password interpolated from deploy/.env, never written in the file), two
  prediction replicas using both memory replicas, haproxy in front, health
  checks and start ordering; the single-node services keep no profile;
- the Kubernetes overlay deploy/k8s/scaled: memory as a Deployment of N
  replicas over the DSN Secret instead of the base StatefulSet, STM in
  PostgreSQL and maintenance in every replica (claimed once per namespace),
  prediction replicas over dns:///locomem-memory:50051, an
  example PostgreSQL StatefulSet;
- the memory configs of both load in the real binary (--print-config).
"""
import glob
import os
import re
import subprocess
import sys
import unittest

import yaml

SRC = os.path.abspath(sys.argv[1]) if len(sys.argv) > 1 else os.getcwd()
BUILD = os.path.abspath(sys.argv[2]) if len(sys.argv) > 2 else ""
DEPLOY = os.path.join(SRC, "deploy")


def load(path):
    with open(os.path.join(DEPLOY, path), encoding="utf-8") as f:
        return [d for d in yaml.safe_load_all(f) if d]


def healthy(dep):
    return {name: c.get("condition") for name, c in dep.items()}


class ComposeScaled(unittest.TestCase):
    def setUp(self):
        self.services = load("compose.yaml")[0]["services"]

    def test_profile_and_single_node_default(self):
        scaled = {"postgres", "memory-1", "memory-2", "prediction-1", "prediction-2", "haproxy"}
        for name in scaled:
            self.assertEqual(self.services[name].get("profiles"), ["scaled"], name)
        for name in ("memory", "prediction"):
            self.assertNotIn("profiles", self.services[name], f"{name} stays in the default profile")
        self.assertEqual(set(self.services), scaled | {"memory", "prediction"})

    def test_postgres_and_memory_replicas_over_its_dsn(self):
        pg = self.services["postgres"]
        self.assertRegex(pg["image"], r"^postgres:15")
        self.assertEqual(pg["environment"]["POSTGRES_PASSWORD"], "${LOCOMEM_PG_PASSWORD:-}")
        self.assertEqual(pg["healthcheck"]["test"][:2], ["CMD", "pg_isready"])
        self.assertTrue(any(v.endswith(":/var/lib/postgresql/data") for v in pg["volumes"]))
        for name in ("memory-1", "memory-2"):
            mem = self.services[name]
            dsn = mem["environment"]["LOCOMEM_PG_DSN"]
            self.assertIn("host=postgres", dsn)
            self.assertIn("password=${LOCOMEM_PG_PASSWORD", dsn, "the password comes from deploy/.env")
            self.assertEqual(healthy(mem["depends_on"]), {"postgres": "service_healthy"})
            self.assertEqual(mem["healthcheck"]["test"][:2], ["CMD", "/usr/bin/locomem-probe"])
            self.assertIn("./scaled/memory.yaml:/etc/locomem/memory.yaml:ro", mem["volumes"])
            self.assertEqual(mem["networks"]["default"]["aliases"], ["memory-pool"])
        for name in ("memory-1", "memory-2"):
            # Maintenance is claimed per namespace in PostgreSQL: every replica runs its pass.
            self.assertNotIn("LOCOMEM_MEMORY_MAINTENANCE_INTERVAL", self.services[name].get("environment", {}))
        scaled = yaml.safe_load(open(os.path.join(DEPLOY, "scaled", "memory.yaml"), encoding="utf-8"))
        self.assertEqual(scaled["stm"]["store"], "postgres", "replicas share each session's STM")
        self.assertGreater(scaled["maintenance_interval_seconds"], 0)
        text = open(os.path.join(DEPLOY, "compose.yaml"), encoding="utf-8").read()
        self.assertFalse(re.search(r"password=(?!\$\{)", text), "no literal password in compose.yaml")

    def test_prediction_replicas_use_both_memory_replicas(self):
        for name in ("prediction-1", "prediction-2"):
            pred = self.services[name]
            cmd = pred["command"]
            self.assertEqual(cmd[cmd.index("--memory") + 1], "dns:///memory-pool:50051")
            self.assertEqual(healthy(pred["depends_on"]),
                             {"memory-1": "service_healthy", "memory-2": "service_healthy"})
            self.assertEqual(pred["healthcheck"]["test"][:2], ["CMD", "/usr/bin/locomem-probe"])
            self.assertNotIn("ports", pred, "only haproxy publishes ports")

    def test_haproxy_in_front_with_the_shipped_config(self):
        lb = self.services["haproxy"]
        self.assertRegex(lb["image"], r"^haproxy:2\.6")
        host, _, target = lb["volumes"][0].partition(":")
        self.assertTrue(os.path.exists(os.path.join(DEPLOY, host)), host)
        self.assertTrue(target.startswith("/usr/local/etc/haproxy/haproxy.cfg"))
        self.assertEqual(healthy(lb["depends_on"]),
                         {"prediction-1": "service_healthy", "prediction-2": "service_healthy"})
        self.assertIn("50051:50051", lb["ports"])
        self.assertIn("8080:8080", lb["ports"])
        cfg = open(os.path.join(DEPLOY, "haproxy", "haproxy.cfg"), encoding="utf-8").read()
        # The config's default server names are the compose services, with /readyz checks.
        for name in ("prediction-1", "prediction-2"):
            self.assertIn("-" + name + "}", cfg)
        self.assertEqual(cfg.count("http-check send meth GET uri /readyz"), 2)
        self.assertRegex(cfg, r"bind \S+ proto h2")


class KubernetesScaled(unittest.TestCase):
    def setUp(self):
        self.objects = []
        for path in sorted(glob.glob(os.path.join(DEPLOY, "k8s", "scaled", "*.yaml"))):
            self.objects += load(os.path.relpath(path, DEPLOY))
        self.by_kind = {}
        for o in self.objects:
            self.by_kind.setdefault(o["kind"], []).append(o)
        self.kust = self.by_kind["Kustomization"][0]

    def test_overlay_lists_its_files_and_the_base(self):
        present = {os.path.basename(p) for p in glob.glob(os.path.join(DEPLOY, "k8s", "scaled", "*.yaml"))}
        self.assertEqual(set(self.kust["resources"]), (present - {"kustomization.yaml"}) | {"../"})
        self.assertEqual(self.kust["namespace"], "locomem")

    def test_memory_deployment_replaces_the_statefulset(self):
        patches = {(p["target"]["kind"], p["target"]["name"]): p["patch"] for p in self.kust["patches"]}
        deleted = yaml.safe_load(patches[("StatefulSet", "locomem-memory")])
        self.assertEqual(deleted["$patch"], "delete")
        dep = [d for d in self.by_kind["Deployment"] if d["metadata"]["name"] == "locomem-memory"][0]
        self.assertGreaterEqual(dep["spec"]["replicas"], 2)
        spec = dep["spec"]["template"]["spec"]
        c = spec["containers"][0]
        dsn = [e for e in c["env"] if e["name"] == "LOCOMEM_PG_DSN"][0]
        self.assertEqual(dsn["valueFrom"]["secretKeyRef"]["name"], "locomem-postgres")
        self.assertIn("grpc", c["readinessProbe"])
        self.assertTrue(spec["securityContext"]["runAsNonRoot"])
        self.assertTrue(c["securityContext"]["readOnlyRootFilesystem"])
        self.assertNotIn("volumeClaimTemplates", dep["spec"])
        # The base's headless Service selects these pods: DNS lists each ready one.
        base_svc = [o for o in load("k8s/memory.yaml") if o["kind"] == "Service"][0]
        self.assertEqual(base_svc["spec"]["clusterIP"], "None")
        labels = dep["spec"]["template"]["metadata"]["labels"]
        self.assertTrue(base_svc["spec"]["selector"].items() <= labels.items())
        self.assertNotIn("CronJob", self.by_kind, "maintenance is claimed by the replicas themselves")
        cfg = yaml.safe_load(self.by_kind["ConfigMap"][0]["data"]["memory.yaml"])
        self.assertEqual(cfg["ltm"]["store"], "postgres")
        self.assertEqual(cfg["stm"]["store"], "postgres")
        self.assertGreater(cfg["maintenance_interval_seconds"], 0)

    def test_prediction_replicas_over_every_memory_replica(self):
        patch = [p for p in self.kust["patches"] if p["target"]["kind"] == "Deployment"][0]
        ops = {op["path"]: op["value"] for op in yaml.safe_load(patch["patch"])}
        self.assertGreaterEqual(ops["/spec/replicas"], 2)
        args = ops["/spec/template/spec/containers/0/args"]
        self.assertEqual(args[args.index("--memory") + 1], "dns:///locomem-memory:50051")

    def test_postgres_example_and_secret_without_values(self):
        sts = self.by_kind["StatefulSet"][0]
        self.assertTrue(sts["spec"]["volumeClaimTemplates"])
        c = sts["spec"]["template"]["spec"]["containers"][0]
        self.assertRegex(c["image"], r"^postgres:15")
        pw = [e for e in c["env"] if e["name"] == "POSTGRES_PASSWORD"][0]
        self.assertEqual(pw["valueFrom"]["secretKeyRef"]["name"], "locomem-postgres")
        secret = self.by_kind["Secret"][0]
        self.assertEqual(secret["stringData"], {"POSTGRES_PASSWORD": "", "LOCOMEM_PG_DSN": ""})


class ScaledMemoryConfig(unittest.TestCase):
    def test_memory_configs_load_in_the_binary(self):
        exe = os.path.join(BUILD, "services/memory/locomem-memory") if BUILD else ""
        if not exe or not os.access(exe, os.X_OK):
            self.skipTest("locomem-memory is not built")
        k8s = [o for o in load("k8s/scaled/memory-config.yaml") if o["kind"] == "ConfigMap"][0]
        inline = os.path.join(BUILD, "scaled-memory-k8s.yaml")
        with open(inline, "w", encoding="utf-8") as f:
            f.write(k8s["data"]["memory.yaml"])
        env = dict(os.environ, LOCOMEM_PG_DSN="host=postgres dbname=locomem")
        for path in (os.path.join(DEPLOY, "scaled", "memory.yaml"), inline):
            r = subprocess.run([exe, "--config", path, "--print-config"], capture_output=True, text=True,
                               timeout=30, env=env)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            self.assertEqual(yaml.safe_load(r.stdout)["ltm"]["store"], "postgres")
