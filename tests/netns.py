"""
Hosts for multi-host tests: Linux network namespaces on one virtual switch.

    with Lab(["ws", "pi0", "pi1"]) as lab:
        argv = lab.run("pi0", ["mocap_bridge", ...])    # the command, run on host pi0
        lab.cut("pi0")                                 # unplug pi0's cable

Every host is a network namespace with its loopback and one veth "cable" into a
switch namespace holding a Linux bridge; hosts get 198.18.0.<k>/24 (RFC 2544's
benchmarking range, part of no real network). Names carry the process id and a
counter, so parallel runs do not collide, and everything is removed on exit, also
after a failure (deleting a namespace deletes its end of each cable). Needs root and
iproute2; :func:`unavailable` says why not, for a skip.
"""

from __future__ import annotations

import itertools
import os
import shutil
import subprocess

SUBNET = '198.18.0'
_counter = itertools.count()


def unavailable() -> str:
    """Why network namespaces cannot be made here ('' if they can)."""
    if shutil.which('ip') is None:
        return "iproute2 ('ip') is not installed"
    if os.geteuid() != 0:
        return 'network namespaces need root'
    probe = f'hbprobe{os.getpid()}'
    made = subprocess.run(['ip', 'netns', 'add', probe], capture_output=True, text=True)
    if made.returncode != 0:
        return f'cannot create a network namespace: {made.stderr.strip()}'
    subprocess.run(['ip', 'netns', 'del', probe], capture_output=True)
    return ''


def _ip(*args: str) -> None:
    done = subprocess.run(['ip', *args], capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f'ip {" ".join(args)}: {done.stderr.strip()}')


class Lab:
    """Network-namespace hosts on one virtual switch, removed on exit."""

    def __init__(self, hosts: list[str]):
        self.tag = f'hb{os.getpid() % 100000}x{next(_counter)}'
        self.switch = f'{self.tag}-sw'
        self.hosts = {h: f'{self.tag}-{h}' for h in hosts}
        self.addresses = {h: f'{SUBNET}.{k + 1}' for k, h in enumerate(hosts)}
        self._ports = {h: f'p{self.tag[2:]}{k}'[:15] for k, h in enumerate(hosts)}
        self._made: list[str] = []

    def __enter__(self) -> 'Lab':
        try:
            self._build()
        except BaseException:
            self.close()
            raise
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def _build(self) -> None:
        for ns in (self.switch, *self.hosts.values()):
            _ip('netns', 'add', ns)
            self._made.append(ns)
            _ip('-n', ns, 'link', 'set', 'lo', 'up')
        _ip('-n', self.switch, 'link', 'add', 'br0', 'type', 'bridge')
        # No IGMP snooping: DDS discovery multicast reaches every port at once.
        _ip('-n', self.switch, 'link', 'set', 'br0', 'type', 'bridge', 'mcast_snooping', '0')
        _ip('-n', self.switch, 'link', 'set', 'br0', 'up')
        for host, ns in self.hosts.items():
            port = self._ports[host]
            _ip(
                'link',
                'add',
                'eth0',
                'netns',
                ns,
                'type',
                'veth',
                'peer',
                'name',
                port,
                'netns',
                self.switch,
            )
            _ip('-n', self.switch, 'link', 'set', port, 'master', 'br0', 'up')
            _ip('-n', ns, 'addr', 'add', f'{self.addresses[host]}/24', 'dev', 'eth0')
            _ip('-n', ns, 'link', 'set', 'eth0', 'up')
            _ip(
                '-n', ns, 'route', 'add', '224.0.0.0/4', 'dev', 'eth0'
            )  # multicast out of the cable

    def run(self, host: str, argv: list[str], env: dict | None = None) -> list[str]:
        """Argv that runs ``argv`` on ``host`` (``env`` set for it alone)."""
        settings = [f'{k}={v}' for k, v in (env or {}).items()]
        return ['ip', 'netns', 'exec', self.hosts[host], 'env', *settings, *map(str, argv)]

    def cut(self, host: str) -> None:
        """Unplug ``host``'s cable at the switch."""
        _ip('-n', self.switch, 'link', 'set', self._ports[host], 'down')

    def close(self) -> None:
        for ns in reversed(self._made):
            subprocess.run(['ip', 'netns', 'del', ns], capture_output=True)
        self._made.clear()
