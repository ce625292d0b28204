"""
Deterministic, fully populated sample instances of any ROS 2 interface type.

Both ends of a round-trip test build the same sample from the same seed, so the
receiving side can check that every field arrived intact without the sample having
to travel twice. Every field gets a value that differs from its default, sequences
get several elements, and floats are chosen so that float32 fields hold them exactly.
"""

from __future__ import annotations

import importlib
import random
import zlib

from rosidl_parser import definition as d

_INT_RANGES = {
    'int8': (-(2**7), 2**7 - 1),
    'uint8': (1, 2**8 - 1),
    'int16': (-(2**15), 2**15 - 1),
    'uint16': (1, 2**16 - 1),
    'int32': (-(2**31), 2**31 - 1),
    'uint32': (1, 2**32 - 1),
    'int64': (-(2**63), 2**63 - 1),
    'uint64': (1, 2**64 - 1),
}


def interface_names(package: str) -> dict[str, list[str]]:
    """Return the package's interfaces by kind, from the ament index (what rosidl generated)."""
    from ament_index_python import get_resource

    content, _ = get_resource('rosidl_interfaces', package)
    kinds: dict[str, list[str]] = {'msg': [], 'srv': [], 'action': []}
    for line in content.splitlines():
        kind, _, file_name = line.partition('/')
        stem, _, ext = file_name.rpartition('.')
        if ext == kind:  # skip the .idl twins
            kinds[kind].append(stem)
    return {k: sorted(v) for k, v in kinds.items()}


def interface_class(package: str, kind: str, name: str):
    return getattr(importlib.import_module(f'{package}.{kind}'), name)


def sample(msg_class, seed: str):
    """Return a message of ``msg_class`` with every field set from ``seed``."""
    rng = random.Random(zlib.crc32(f'{seed}/{msg_class.__module__}.{msg_class.__name__}'.encode()))
    return _fill_message(msg_class, rng)


def _fill_message(msg_class, rng: random.Random):
    msg = msg_class()
    for field, slot_type in zip(msg_class.get_fields_and_field_types(), msg_class.SLOT_TYPES):
        setattr(msg, field, _value(slot_type, rng))
    return msg


def _value(slot_type, rng: random.Random):
    if isinstance(slot_type, d.Array):
        return [_value(slot_type.value_type, rng) for _ in range(slot_type.size)]
    if isinstance(slot_type, d.AbstractSequence):
        length = rng.randint(2, 4)
        if isinstance(slot_type, d.BoundedSequence):
            length = min(length, slot_type.maximum_size)
        return [_value(slot_type.value_type, rng) for _ in range(length)]
    if isinstance(slot_type, d.NamespacedType):
        module = importlib.import_module('.'.join(slot_type.namespaces))
        return _fill_message(getattr(module, slot_type.name), rng)
    if isinstance(slot_type, (d.AbstractString, d.AbstractWString)):
        text = ''.join(
            rng.choice('abcdefgh_ijkl-mnop xyz0123456789') for _ in range(rng.randint(3, 12))
        )
        if isinstance(slot_type, (d.BoundedString, d.BoundedWString)):
            text = text[: slot_type.maximum_size]
        return text
    if isinstance(slot_type, d.BasicType):
        kind = slot_type.typename
        if kind == 'boolean':
            return True  # False is every bool's default
        if kind in ('float', 'double'):
            # k/64 with |k| < 2**20: exact in float32 and never the default 0.0.
            return rng.choice([-1, 1]) * rng.randint(1, 2**20) / 64.0
        if kind in _INT_RANGES:
            low, high = _INT_RANGES[kind]
            value = rng.randint(low, high)
            return value if value != 0 else 1
        if kind == 'char':
            return chr(rng.randint(ord('a'), ord('z')))
        if kind == 'octet':
            return bytes([rng.randint(1, 255)])
    raise TypeError(f'no sample value for field type {slot_type!r}')
