"""Run processes inside a private network namespace for LCM multicast (docs/design.md §8).

The namespace's only interface is loopback, up, multicast on, with the route 224.0.0.0/4 on it,
so ``udpm://`` LCM traffic can never leave it. As root the namespace is made with ``unshare -n``;
otherwise with ``unshare -rn`` (a user namespace maps the caller to root), where the kernel
allows it.

One command::

    from quadctl import netns
    netns.run([sys.executable, "tool.py"], check=True)

Several processes that talk to each other (they share one namespace)::

    with netns.Namespace() as ns:
        controller = ns.popen(["build/quadctl", ...])
        ns.run([sys.executable, "-m", "quadctl", "..."], check=True)
        controller.terminate()
"""
import os
import shutil
import subprocess

__all__ = ["available", "wrap", "run", "popen", "Namespace", "NetnsError"]


class NetnsError(RuntimeError):
    """The namespace could not be made (no unshare/ip, or not permitted)."""


def _ip():
    ip = shutil.which("ip") or next(
        (p for p in ("/usr/sbin/ip", "/sbin/ip", "/usr/bin/ip") if os.path.exists(p)), None)
    if ip is None:
        raise NetnsError("'ip' not found (Debian: apt-get install iproute2)")
    return ip


def _setup_script():
    ip = _ip()
    return (f"{ip} link set lo up && {ip} link set lo multicast on && "
            f"{ip} route add 224.0.0.0/4 dev lo")


def _is_root():
    return os.geteuid() == 0


def _unshare():
    unshare = shutil.which("unshare")
    if unshare is None:
        raise NetnsError("'unshare' not found (Debian: util-linux)")
    return [unshare, "-n"] if _is_root() else [unshare, "-rn"]


def wrap(argv):
    """The command line that runs `argv` in a new private namespace (set up first)."""
    if isinstance(argv, (str, bytes)):
        raise TypeError("argv must be a list of arguments, not a string")
    # sh -c '<setup> && exec "$@"' <name> argv...: arguments are passed through unquoted-safe.
    return [*_unshare(), "--", "sh", "-c", _setup_script() + ' && exec "$@"', "quadctl-netns",
            *[os.fspath(a) for a in argv]]


def run(argv, **kwargs):
    """subprocess.run(argv, **kwargs) inside a new private network namespace."""
    return subprocess.run(wrap(argv), **kwargs)


def popen(argv, **kwargs):
    """subprocess.Popen(argv, **kwargs) inside a new private network namespace."""
    return subprocess.Popen(wrap(argv), **kwargs)


def available():
    """(True, "") if a namespace can be made here, else (False, why)."""
    try:
        r = run(["true"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=10)
    except (NetnsError, OSError, subprocess.TimeoutExpired) as e:
        return False, str(e)
    if r.returncode != 0:
        return False, f"unshare failed ({r.returncode}): {r.stderr.decode(errors='replace').strip()}"
    return True, ""


class Namespace:
    """One private network namespace that several processes join (context manager).

    A holder process (``sleep``) keeps the namespace alive; run() and popen() enter it with
    nsenter. Leaving the context kills the holder; processes still inside keep the namespace
    until they exit, so stop them first.
    """

    def __init__(self, startup_timeout=10.0):
        self._timeout = startup_timeout
        self._holder = None

    def __enter__(self):
        self.start()
        return self

    def __exit__(self, *exc):
        self.close()

    @property
    def pid(self):
        """pid of a process inside the namespace (for nsenter -t)."""
        if self._holder is None:
            raise NetnsError("namespace not started")
        return self._holder.pid

    def start(self):
        if self._holder is not None:
            return
        nsenter = shutil.which("nsenter")
        if nsenter is None:
            raise NetnsError("'nsenter' not found (Debian: util-linux)")
        self._nsenter = nsenter
        # unshare and sh exec in place, so the holder's pid is inside the namespace; it prints
        # "ready" once loopback and the multicast route are set up.
        self._holder = subprocess.Popen(
            wrap(["sh", "-c", "echo ready && exec sleep 2147483647"]),
            stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        line = self._holder.stdout.readline().decode(errors="replace").strip()
        if line != "ready":
            self._holder.kill()
            _, err = self._holder.communicate(timeout=self._timeout)
            self._holder = None
            raise NetnsError("could not make a private network namespace: " +
                             err.decode(errors="replace").strip())

    def wrap(self, argv):
        """The command line that runs `argv` inside this namespace."""
        if isinstance(argv, (str, bytes)):
            raise TypeError("argv must be a list of arguments, not a string")
        enter = [self._nsenter, "-t", str(self.pid), "-n"]
        if not _is_root():  # join the user namespace too, keeping our own uid
            enter += ["-U", "--preserve-credentials"]
        return [*enter, "--", *[os.fspath(a) for a in argv]]

    def run(self, argv, **kwargs):
        return subprocess.run(self.wrap(argv), **kwargs)

    def popen(self, argv, **kwargs):
        return subprocess.Popen(self.wrap(argv), **kwargs)

    def close(self):
        if self._holder is None:
            return
        self._holder.kill()
        self._holder.communicate()
        self._holder = None
