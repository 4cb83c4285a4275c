"""On the robot's own computer (docs/real-robot.md): `quadctl doctor` (in a private network
namespace, as root and as an unprivileged user with and without the documented limits), `--cpu`
(the loop's thread pinned, the others kept off its CPU, read from /proc), and `cmake --install`
into a temporary prefix run from there: the full build always, the robot build
(-DQUADCTL_SIMULATION=OFF, tools/robot-build.sh) and its .deb when build-robot/ exists.
"""
import json
import os
import pathlib
import shutil
import signal
import subprocess
import time

import pytest

from conftest import REPO, tool_env

QUADCTL = str(REPO / "build" / "quadctl")
ROBOT_BUILD = REPO / "build-robot"
ENV = tool_env(QUADCTL_TEST=1)


def doctor_lines(stdout):
    """{check name: (ok, detail)} of quadctl doctor's output."""
    out = {}
    for line in stdout.splitlines():
        if line.startswith("  ok  ") or line.startswith("  FAIL"):
            status, rest = line[2:6].strip(), line[8:]
            name, detail = rest[:20].strip(), rest[21:]
            out[name] = (status == "ok", detail)
    return out


# ---- quadctl doctor ------------------------------------------------------------------------------

def test_doctor_finds_the_robot_subnet_or_says_how(netns):
    """No interface on 192.168.123.0/24 in a fresh namespace: FAIL with the fix, exit 1; an address
    .162/24 passes; the motor board's .10 clashes (on x86_64)."""
    with netns.Namespace() as ns:
        r = ns.run([QUADCTL, "doctor"], env=ENV, capture_output=True, text=True, timeout=60)
        lines = doctor_lines(r.stdout)
        assert lines["robot network"] == (False, "no interface on 192.168.123.0/24"), r.stdout
        assert "fix: an interface on the robot's subnet: ip addr add 192.168.123.162/24" in r.stdout
        assert r.returncode == 1, r.stdout
        # the namespace's own loopback stands in for the Ethernet port (no dummy or veth needed)
        ns.run(["ip", "addr", "add", "192.168.123.162/24", "dev", "lo"], check=True, timeout=30)
        r = ns.run([QUADCTL, "doctor", "--interface", "lo"], env=ENV, capture_output=True, text=True, timeout=60)
        lines = doctor_lines(r.stdout)
        assert lines["robot network"] == (True, "lo 192.168.123.162/24 mtu 65536"), r.stdout
        # exit 0 exactly when no check failed (the others depend on the machine)
        assert (r.returncode == 0) == all(ok for ok, _ in lines.values()), r.stdout
        r = ns.run([QUADCTL, "doctor", "--interface", "eth9"], env=ENV, capture_output=True, text=True, timeout=60)
        assert doctor_lines(r.stdout)["robot network"][0] is False and r.returncode == 1
        ns.run(["ip", "addr", "del", "192.168.123.162/24", "dev", "lo"], check=True, timeout=30)
        ns.run(["ip", "addr", "add", "192.168.123.10/24", "dev", "lo"], check=True, timeout=30)
        r = ns.run([QUADCTL, "doctor"], env=ENV, capture_output=True, text=True, timeout=60)
        ok, detail = doctor_lines(r.stdout)["robot network"]
        if os.uname().machine == "x86_64":
            assert not ok and "clashes with the motor board" in detail, r.stdout
    # nothing was sent: doctor opens no socket to the robot (the namespace had no route anyway)


def as_nobody(argv, limits="", caps=()):
    """argv run as the user nobody after `ulimit` options, with only the capabilities `caps`
    (ambient: what `setcap ...+ep` on the executable gives)."""
    setpriv = shutil.which("setpriv")
    if setpriv is None or os.geteuid() != 0:
        pytest.skip("needs root and setpriv (util-linux) to become an unprivileged user")
    add = "".join(f",+{c}" for c in caps)
    drop = f"{setpriv} --reuid=65534 --regid=65534 --clear-groups --inh-caps=-all{add}"
    if caps:
        drop += f" --ambient-caps={add[1:]}"
    return subprocess.run(["sh", "-c", f"{limits} exec {drop} " + " ".join(argv)], env=ENV, capture_output=True,
                          text=True, timeout=120)


REAL_TIME_CHECKS = ("rtprio limit", "memlock limit", "SCHED_FIFO", "mlockall")


def test_doctor_and_rt_priority_as_a_user_without_and_with_the_set_up():
    """Real time without root: nobody with Debian's default limits (rtprio 0, memlock 8 MiB) fails
    the limits, SCHED_FIFO and mlockall, each with its fix, and `--rt-priority` refuses naming the
    fix; with the capabilities docs/real-robot.md's setcap line gives, the same user passes all four
    and runs the loop at SCHED_FIFO. The limits.conf route, where this machine's root may raise
    limits (it needs CAP_SYS_RESOURCE)."""
    r = as_nobody([QUADCTL, "doctor", "--rt-priority", "80"], limits="ulimit -r 0 && ulimit -l 8192 &&")
    lines = doctor_lines(r.stdout)
    for name in REAL_TIME_CHECKS:
        assert lines[name][0] is False, (name, r.stdout + r.stderr)
    assert "RLIMIT_RTPRIO 0, wanted 80" in lines["rtprio limit"][1]
    assert "fix: add 'USER - rtprio 98'" in r.stdout and "fix: add 'USER - memlock unlimited'" in r.stdout
    assert r.returncode == 1
    sim = [QUADCTL, "sim", "--realtime", "--no-lcm", "--quiet", "--duration", "0.5", "--rt-priority", "80"]
    r = as_nobody(sim, limits="ulimit -r 0 && ulimit -l 8192 &&")
    assert r.returncode == 2 and "mlockall failed" in r.stderr and "quadctl doctor" in r.stderr, r.stderr
    r = as_nobody([QUADCTL, "doctor", "--rt-priority", "80"], caps=("sys_nice", "ipc_lock"))
    lines = doctor_lines(r.stdout)
    for name in REAL_TIME_CHECKS:
        assert lines[name][0] is True, (name, r.stdout + r.stderr)
    r = as_nobody(sim, caps=("sys_nice", "ipc_lock"))
    assert r.returncode == 0, r.stderr
    raise_limits = subprocess.run(["sh", "-c", "ulimit -r 98 && ulimit -l unlimited"], capture_output=True)
    if raise_limits.returncode == 0:  # else root here lacks CAP_SYS_RESOURCE (a container)
        r = as_nobody([QUADCTL, "doctor", "--rt-priority", "80"], limits="ulimit -r 98 && ulimit -l unlimited &&")
        lines = doctor_lines(r.stdout)
        for name in REAL_TIME_CHECKS:
            assert lines[name][0] is True, (name, r.stdout + r.stderr)


# ---- --cpu ---------------------------------------------------------------------------------------

def threads(pid):
    """[(name, allowed CPUs, scheduling policy)] of a process's threads, from /proc."""
    out = []
    for task in pathlib.Path(f"/proc/{pid}/task").iterdir():
        try:
            name = (task / "comm").read_text().strip()
            allowed = next(line.split(":")[1].strip() for line in (task / "status").read_text().splitlines()
                           if line.startswith("Cpus_allowed_list"))
            policy = int((task / "stat").read_text().rsplit(")", 1)[1].split()[38])
        except (FileNotFoundError, ProcessLookupError):
            continue
        out.append((name, allowed, policy))
    return out


def test_cpu_pins_the_loop_alone_and_keeps_the_other_threads_off():
    cpus = sorted(os.sched_getaffinity(0))
    if len(cpus) < 2:
        pytest.skip("needs two CPUs")
    cpu = cpus[-1]
    p = subprocess.Popen([QUADCTL, "sim", "--realtime", "--no-lcm", "--duration", "20", "--cpu", str(cpu),
                          "--rt-priority", "10"], env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 30
        seen = []
        while time.monotonic() < deadline:  # until the loop runs: its thread at SCHED_FIFO (1)
            seen = threads(p.pid)
            if any(policy == 1 for _, _, policy in seen) and {"lcm-receive", "lcm-publish", "progress"} <= {
                    n for n, _, _ in seen}:
                break
            time.sleep(0.1)
    finally:
        p.send_signal(signal.SIGINT)
        p.communicate(timeout=30)
    loop = [t for t in seen if t[2] == 1]
    assert loop == [("quadctl", str(cpu), 1)], seen
    others = [t for t in seen if t[2] != 1]
    assert {n for n, _, _ in others} == {"lcm-receive", "lcm-publish", "progress"}, seen
    for name, allowed, policy in others:
        assert str(cpu) not in allowed.replace("-", ",").split(",") and policy == 0, (name, allowed, policy)
    assert p.returncode == 0


@pytest.mark.parametrize("taskset, cpu, text", [
    (None, "4096", "--cpu: expected a CPU number (0 to 1023), got '4096'"),
    (None, "x", "--cpu: expected a number, got 'x'"),
    ("0", "1", "--cpu 1: not a CPU this process may use (0)"),
    ("0", "0", "--cpu 0: it is the only CPU this process may use"),
])
def test_cpu_refusals(taskset, cpu, text):
    if taskset is not None and shutil.which("taskset") is None:
        pytest.skip("taskset (util-linux) not installed")
    argv = ([shutil.which("taskset"), "-c", taskset] if taskset else []) + [
        QUADCTL, "sim", "--no-lcm", "--quiet", "--duration", "0.1", "--cpu", cpu]
    r = subprocess.run(argv, env=ENV, capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and text in r.stderr, r.stderr


# ---- the install -----------------------------------------------------------------------------------

BUILDS = [pytest.param(REPO / "build", id="full"), pytest.param(ROBOT_BUILD, id="robot")]


def installed(build, prefix):
    if not (build / "quadctl").exists():
        pytest.skip(f"{build.name}/ not built (tools/robot-build.sh builds the robot build; CI runs it)")
    subprocess.run(["cmake", "--install", str(build), "--prefix", str(prefix), "--component", "quadctl"],
                   check=True, capture_output=True, timeout=120)
    return prefix / "bin" / "quadctl"


def lockstep_run(netns, exe, emulator, tmp_path):
    """go1-low from `exe` against emulate-go1 from `emulator` in lockstep on loopback: stand up, trot
    5 s, stand; its summary."""
    summary = tmp_path / "go1.json"
    with netns.Namespace() as ns:
        emu = ns.popen([emulator, "emulate-go1", "--lockstep", "--no-lcm", "--quiet"], env=ENV,
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            time.sleep(0.5)
            g = ns.run([exe, "go1-low", "--robot-ip", "127.0.0.1", "--no-lcm", "--quiet", "--start", "stand",
                        "--at", "3:trot", "--at", "8:stand", "--duration", "10", "--link-timeout", "0.1",
                        "--set", "safety.max_stale_ticks=150", "--summary", str(summary)],
                       env=ENV, capture_output=True, text=True, timeout=300)
        finally:
            emu.send_signal(signal.SIGTERM)
            emu.communicate(timeout=30)
    assert g.returncode == 0, g.stderr
    return json.loads(summary.read_text())


@pytest.mark.long
@pytest.mark.parametrize("build", BUILDS)
def test_the_install_runs_from_its_prefix(build, tmp_path, netns):
    """cmake --install into a temporary prefix: the executable finds the model files and the default
    config under PREFIX/share/quadctl (not the source tree), its help works, and it drives the
    emulator in lockstep from there."""
    prefix = tmp_path / "prefix"
    exe = installed(build, prefix)
    share = prefix / "share" / "quadctl" / "models" / "go1"
    assert (share / "quadctl.yaml").exists() and (share / "go1.urdf").exists()
    r = subprocess.run([exe, "go1-low", "--help"], env=ENV, capture_output=True, text=True, timeout=30)
    assert r.returncode == 0 and "--robot-ip" in r.stdout and "--cpu" in r.stdout, r.stderr
    r = subprocess.run([exe, "config"], env=ENV, capture_output=True, text=True, timeout=30)
    assert r.returncode == 0 and f"'{share / 'quadctl.yaml'}'" in r.stdout, r.stdout + r.stderr
    emulator = exe if build.name == "build" else QUADCTL  # the robot build has no emulator
    s = lockstep_run(netns, str(exe), emulator, tmp_path)
    assert s["backend"] == "go1-low" and s["falls"] == 0 and s["final_mode"] == "stand", s
    if build.name != "build":
        r = subprocess.run([exe, "sim", "--duration", "1"], env=ENV, capture_output=True, text=True, timeout=30)
        assert r.returncode == 2 and "built without simulation" in r.stderr, r.stderr
        libs = subprocess.run(["ldd", str(exe)], capture_output=True, text=True, timeout=30).stdout
        assert "mujoco" not in libs, libs


def test_the_robot_build_deb(tmp_path):
    """cpack's .deb of the robot build (tools/robot-build.sh makes it): its files, its dependencies
    (dpkg-shlibdeps: no MuJoCo), and the executable unpacked from it runs."""
    debs = sorted(ROBOT_BUILD.glob("quadctl-robot_*.deb"))
    if not debs:
        pytest.skip("no robot build package (tools/robot-build.sh builds it; CI runs it)")
    deb = debs[-1]
    info = subprocess.run(["dpkg-deb", "--field", str(deb), "Package", "Depends", "Architecture"],
                          capture_output=True, text=True, check=True, timeout=30).stdout
    assert "Package: quadctl-robot" in info and "liblcm" in info and "mujoco" not in info, info
    subprocess.run(["dpkg-deb", "-x", str(deb), str(tmp_path)], check=True, timeout=60)
    exe = tmp_path / "usr" / "bin" / "quadctl"
    assert (tmp_path / "usr" / "share" / "quadctl" / "models" / "go1" / "quadctl.yaml").exists()
    r = subprocess.run([exe, "config"], env=ENV, capture_output=True, text=True, timeout=30)
    assert r.returncode == 0 and str(tmp_path / "usr" / "share" / "quadctl") in r.stdout, r.stdout + r.stderr
