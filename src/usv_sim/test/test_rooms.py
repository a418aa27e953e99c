"""usv_sim's rooms stay apart: no import runs back up, no module or class grows past its size."""

import ast
import os

import usv_sim

ROOMS = ('sim', 'record', 'lab')
"""From the lowest floor up: the simulation, recording and replay, the experiment lab."""
MAX_MODULE_LINES = 400
MAX_CLASS_LINES = 150
ROOT = os.path.dirname(usv_sim.__file__)


def modules():
    for folder, dirs, files in os.walk(ROOT):
        dirs[:] = sorted(d for d in dirs if d != '__pycache__')
        for f in sorted(files):
            if f.endswith('.py'):
                path = os.path.join(folder, f)
                yield os.path.relpath(path, ROOT).replace(os.sep, '/'), path


def room_of(dotted_or_path):
    """Return a module's floor (index in ROOMS), or None for the package's own __init__."""
    first = dotted_or_path.replace('.', '/').split('/')[0]
    return ROOMS.index(first) if first in ROOMS else None


def usv_sim_imports(path):
    tree = ast.parse(open(path, encoding='utf-8').read())
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [node.module]
        elif isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        else:
            continue
        for name in names:
            if name.startswith('usv_sim.'):
                yield node.lineno, name[len('usv_sim.'):]


def test_every_module_is_in_a_room_and_says_what_it_does_in_one_line():
    for rel, path in modules():
        assert rel == '__init__.py' or room_of(rel) is not None, f'{rel}: in no room'
        doc = ast.get_docstring(ast.parse(open(path, encoding='utf-8').read()), clean=False)
        assert doc and doc.strip().split('\n')[0].strip(), f'{rel}: no one-line docstring'


def test_no_import_runs_back_up():
    up = []
    for rel, path in modules():
        here = room_of(rel)
        for line, target in usv_sim_imports(path):
            there = room_of(target)
            if here is not None and there is not None and there > here:
                up.append(f'{rel}:{line} ({ROOMS[here]}) imports usv_sim.{target} '
                          f'({ROOMS[there]})')
    assert not up, '\n'.join(up)


def test_no_module_over_400_lines_and_no_class_over_150():
    big = []
    for rel, path in modules():
        text = open(path, encoding='utf-8').read()
        if text.count('\n') > MAX_MODULE_LINES:
            big.append(f'{rel}: {text.count(chr(10))} lines')
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, ast.ClassDef):
                size = node.end_lineno - node.lineno + 1
                if size > MAX_CLASS_LINES:
                    big.append(f'{rel}: class {node.name}: {size} lines')
    assert not big, '\n'.join(big)
