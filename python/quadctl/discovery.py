"""Finding the controllers on an LCM URL (docs/design.md, "Instances"): opening the URL, reading
the instance id off a published message, and listening for who publishes there.

Used by `send` (commander.py), by `connection.Connection` (teleop, monitor) and by `quadctl.Robot`
(client.py).
"""
import select
import time

from quadctl import lcm_channels as ch

LISTEN_SECONDS = 0.3  # how long send listens for the controllers on the URL (they publish at 1 kHz)


def open_lcm(url):
    """An lcm.LCM on `url`, or a RuntimeError with a hint."""
    import lcm
    try:
        return lcm.LCM(url)
    except Exception as e:  # noqa: BLE001
        raise RuntimeError(
            f"cannot open LCM at {url}: {e}\n(on this machine udpm:// multicast works only inside a "
            "private network namespace, see quadctl.netns)") from e


def instance_of(channel, data):
    """The `instance` id of one message a controller published on `channel`, or None when it is not
    that channel's type (another build's message). Cheap enough for 1 kHz: the fingerprint and the
    last 8 bytes (`instance` is the last field of every published type, lcm_types/)."""
    from quadctl import lcm_log
    if channel not in ch.PUBLISHED_CHANNELS:
        raise KeyError(channel)
    cls = lcm_log.message_types()[channel]
    if len(data) < 16 or data[:8] != cls._get_packed_fingerprint():
        return None
    return int.from_bytes(data[-8:], "big", signed=True)


def listen_for_instances(lc, seconds):
    """{instance id: messages heard} of the controllers publishing on lc's URL within `seconds`, in
    the order first heard (None: messages that did not decode)."""
    seen = {}

    def on_message(channel, data):
        i = instance_of(channel, data)
        seen[i] = seen.get(i, 0) + 1
    subs = [lc.subscribe(c, on_message) for c in ch.PUBLISHED_CHANNELS]
    end = time.monotonic() + seconds
    try:
        while (left := end - time.monotonic()) > 0:
            if select.select([lc.fileno()], [], [], left)[0]:
                lc.handle()
    finally:
        for sub in subs:
            lc.unsubscribe(sub)
    return seen


def describe_instances(seen):
    """'instance 5: 300 messages, instance 6: 298 messages' of listen_for_instances' answer."""
    return ", ".join(f"instance {'?' if i is None else i}: {n} messages" for i, n in seen.items())
