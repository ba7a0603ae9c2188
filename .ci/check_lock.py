"""Fails unless this virtual environment holds exactly the packages a CI lock file names.

Usage: python .ci/check_lock.py LOCK [PROJECT]. Every `name==version` line of LOCK must be installed
at that version, and nothing else may be installed but PROJECT (the package under test). Prints the
comparison, so that a CI log shows `pip freeze` against the lock.
"""

import re
import sys
from importlib import metadata


def canonical(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def main() -> int:
    lock_path = sys.argv[1]
    project = canonical(sys.argv[2]) if len(sys.argv) > 2 else None
    locked: dict[str, str] = {}
    with open(lock_path) as f:
        for line in f:
            m = re.match(r"^([A-Za-z0-9][A-Za-z0-9._-]*)(\[[^\]]*\])?==([^\s;]+)", line)
            if m:
                locked[canonical(m.group(1))] = m.group(3)
    installed = {canonical(d.metadata["Name"]): d.version for d in metadata.distributions()}
    wrong = {n: (v, installed.get(n)) for n, v in locked.items() if installed.get(n) != v}
    extra = sorted(n for n in installed if n not in locked and n != project)
    for n, (want, got) in sorted(wrong.items()):
        print(f"{lock_path}: {n}=={want} locked, {'not installed' if got is None else got + ' installed'}")
    for n in extra:
        print(f"{lock_path}: {n}=={installed[n]} installed but not locked")
    if wrong or extra:
        return 1
    print(f"{lock_path}: all {len(locked)} locked packages installed at their versions, nothing else")
    return 0


if __name__ == "__main__":
    sys.exit(main())
