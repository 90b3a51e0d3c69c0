"""The note a store keeps of its last annotation: what its reference columns were computed from besides the rows
(the references' values and the code reading them), so a rerun that changed neither reads nothing to redo them."""
import hashlib
import json
from pathlib import Path

NOTE = "annotated"
CODE = ("annotate.py", "contract.py")      # the annotation's code, beside this file (hashed, not imported)


def digest(t_refs, seeded=None, lowers=None):
    """A hash of annotate()'s inputs besides the store (each mapping problem key -> seconds) and of its code."""
    inputs = [sorted((str(k), float(v)) for k, v in (mapping or {}).items()) for mapping in (t_refs, seeded, lowers)]
    code = [hashlib.sha256((Path(__file__).parent / name).read_bytes()).hexdigest() for name in CODE]
    return hashlib.sha256(json.dumps([inputs, code]).encode()).hexdigest()


def current(store, t_refs, seeded=None, lowers=None):
    """Whether the store's rows are as its last annotation left them, with these inputs and this code."""
    return store.notes.get(NOTE) == digest(t_refs, seeded, lowers)
