"""docs/configuration.md's reference is the schema's: tools/config_reference.py, run again, writes
what is there (regenerate -> compare), and `quadctl config --describe` lists every key the loader
reads."""
import json
import subprocess
import sys

from conftest import REPO, tool_env

QUADCTL = str(REPO / "build" / "quadctl")


def test_the_reference_in_docs_is_current():
    r = subprocess.run([sys.executable, str(REPO / "tools" / "config_reference.py"), "--check"], env=tool_env(),
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stdout + r.stderr


def test_describe_lists_every_section_and_key_of_the_shipped_config():
    import yaml
    r = subprocess.run([QUADCTL, "config", "--describe", "--json"], env=tool_env(), capture_output=True, text=True,
                       timeout=60)
    assert r.returncode == 0, r.stderr
    described = {s["name"]: s["keys"] for s in json.loads(r.stdout)["sections"]}
    shipped = yaml.safe_load((REPO / "models" / "go1" / "quadctl.yaml").read_text())
    assert list(described) == list(shipped)  # every section, in file order
    for name, keys in shipped.items():
        listed = {k["key"] for k in described[name]}
        assert set(keys) <= listed, (name, set(keys) - listed)
        for k in described[name]:
            if name != "path":  # the path lists every type's keys
                assert k["key"] in keys, (name, k["key"])
            if k["key"] in keys and name != "model":
                assert k["value"] == keys[k["key"]] or k["type"] == "3x3 gain", (name, k)
            assert k["description"], (name, k["key"])


def test_config_checks_a_file_and_refuses_a_bad_one(tmp_path):
    r = subprocess.run([QUADCTL, "config"], env=tool_env(), capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and "every key given" in r.stdout, r.stderr
    r = subprocess.run([QUADCTL, "config", "--set", "gait.occupancy=1.2"], env=tool_env(), capture_output=True,
                       text=True, timeout=60)
    assert r.returncode == 2 and "gait.occupancy: value 1.2 is out of range (0, 1)" in r.stderr, r.stderr
    r = subprocess.run([QUADCTL, "config", "--json"], env=tool_env(), capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "--json requires --describe" in r.stderr, r.stderr
