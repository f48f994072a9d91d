"""Every service of every node is created through ``guarded`` (service_guard.py), and the
packages' copies of that module are the same to the letter."""
from __future__ import annotations

import ast
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / 'src'
COPIES = ('ilcrf_node', 'perception_node', 'placing_node', 'anticipation_node')
NODES = COPIES + ('sim_bridge',)


def test_the_copies_of_service_guard_are_identical():
    texts = {pkg: (SRC / pkg / pkg / 'service_guard.py').read_text() for pkg in COPIES}
    assert len(set(texts.values())) == 1, 'service_guard.py differs between the packages'


def test_every_service_callback_is_guarded():
    for pkg in NODES:
        tree = ast.parse((SRC / pkg / pkg / 'node.py').read_text())
        calls = [n for n in ast.walk(tree) if isinstance(n, ast.Call)
                 and isinstance(n.func, ast.Attribute) and n.func.attr == 'create_service']
        assert calls, pkg
        for call in calls:
            callback = call.args[2] if len(call.args) > 2 else None
            assert (isinstance(callback, ast.Call) and isinstance(callback.func, ast.Name)
                    and callback.func.id == 'guarded'), \
                f'{pkg}/node.py line {call.lineno}: create_service without guarded(...)'
