"""quadctl.connection.Connection: one LCM URL as the tools and quadctl.Robot use it.

The handle (discovery.open_lcm), the filter to one controller's messages (its instance id, read off
the message by discovery.instance_of), the controllers heard, the latest message of a 1 kHz channel
decoded only when looked at, eager decoding for events, messages that do not decode counted (never
fatal), and publishing with the `target` of the controller meant. Used by `send`, `teleop`,
`monitor` and quadctl.Robot (client.py).
"""
import select
import time

from quadctl import discovery, lcm_log
from quadctl import lcm_channels as ch


class Connection:
    """url: the LCM provider. instance: the controller whose messages pass (None: any);
    first_heard: with instance None, follow the first controller whose controller_state_t is heard.
    Raises RuntimeError (with a hint) when the URL does not open."""

    def __init__(self, url, instance=None, first_heard=False):
        self.url = url
        self.lc = discovery.open_lcm(url)
        self.instance = instance
        self.first_heard = first_heard
        self.ids = {}            # instance id -> [controller_state_t count, monotonic last heard]
        self.bad_messages = 0    # messages that did not decode
        self.received = {}       # channel -> monotonic time of the last message that passed
        self.counts = {}         # channel -> messages that passed
        self._raw = {}
        self._latest = {}

    @property
    def target(self):
        """The `target` of the commands: the instance meant, 0 = any."""
        return self.instance or 0

    def fileno(self):
        return self.lc.fileno()

    def _passes(self, channel, data):
        i = discovery.instance_of(channel, data)
        if channel == ch.CONTROLLER_STATE:
            seen = self.ids.setdefault(i, [0, 0.0])
            seen[0] += 1
            seen[1] = time.monotonic()
            if self.instance is None and self.first_heard:
                self.instance = i
        if self.instance is not None and i != self.instance:
            return False
        self.received[channel] = time.monotonic()
        self.counts[channel] = self.counts.get(channel, 0) + 1
        return True

    def heard(self, within=1.0):
        """{instance id: controller_state_t messages} of the controllers heard in the last `within` s."""
        now = time.monotonic()
        return {i: n for i, (n, t) in self.ids.items() if now - t <= within}

    def keep_latest(self, channel, on_message=None):
        """Keep the newest message of `channel` (the controller's), decoded by latest(); calls
        on_message(channel) after each one."""
        def handler(c, data):
            if self._passes(c, data):
                self._raw[c] = data
                if on_message is not None:
                    on_message(c)
        return self.lc.subscribe(channel, handler)

    def latest(self, channel):
        """The newest message of a keep_latest channel, decoded (None before the first)."""
        raw = self._raw.pop(channel, None)
        if raw is not None:
            try:
                self._latest[channel] = lcm_log.message_types()[channel].decode(raw)
            except ValueError:
                self.bad_messages += 1
        return self._latest.get(channel)

    def fresh(self, channel):
        """Whether a message of `channel` arrived that latest() has not decoded yet."""
        return channel in self._raw

    def on_decoded(self, channel, callback):
        """callback(message) for each message of `channel` (the controller's), decoded."""
        cls = lcm_log.message_types()[channel]

        def handler(c, data):
            if not self._passes(c, data):
                return
            try:
                m = cls.decode(data)
            except ValueError:
                self.bad_messages += 1
                return
            callback(m)
        return self.lc.subscribe(channel, handler)

    def publish(self, channel, msg):
        """Publish msg (an lcm type) with the target of this connection."""
        msg.target = self.target
        self.lc.publish(channel, msg.encode())

    def controllers(self, seconds=discovery.LISTEN_SECONDS):
        """Listen `seconds` on every published channel: {instance id: messages} of the controllers
        heard, in the order first heard (None: messages that did not decode). The messages heard
        meanwhile are not handed to this connection's subscriptions."""
        return discovery.listen_for_instances(self.lc, seconds)

    def handle(self, timeout=0.0):
        """Handle one message, waiting up to `timeout` s for it; whether there was one."""
        if select.select([self.lc.fileno()], [], [], timeout)[0]:
            self.lc.handle()
            return True
        return False

    def handle_pending(self, timeout=0.0):
        """Handle the messages waiting (waiting up to `timeout` s for the first)."""
        while self.handle(timeout):
            timeout = 0.0

    def spin(self, seconds):
        """Handle messages for `seconds`."""
        end = time.monotonic() + seconds
        while (left := end - time.monotonic()) > 0:
            if select.select([self.lc.fileno()], [], [], left)[0]:
                self.lc.handle()
