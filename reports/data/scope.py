"""Which stored cells belong to the config of the store's last run: its cell keys, expanded from meta.json's
config_text the way `roverbench run` expanded it (a changed option, a bumped version, a dropped solver, N or terrain
gives other keys), so the report can leave the others out and list them."""
from pathlib import Path

LONGEST = 120       # characters of an expansion error quoted in the note (a config error lists every known key)


def config_keys(meta):
    """(keys, why): the set of cell keys of the last run's config, or None and why it cannot be known here (no
    config in meta.json: why is None; a config that no longer parses or expands: its error in one line)."""
    text = meta.get("config_text")
    if not isinstance(text, str) or not text.strip():
        return None, None
    from roverbench.bench.grid.config import parse
    from roverbench.bench.grid.expand import expand
    path = meta.get("config_path")
    base = Path(path).resolve().parent if isinstance(path, str) and Path(path).is_file() else None
    try:
        config = parse(text, default_name=str(meta.get("config_name") or "config"), base=base)
        return {cell.key for cell in expand(config).cells}, None
    except Exception as exc:  # any failure to rebuild the grid here (a plugin gone, a terrain file moved): say it
        text = f"{type(exc).__name__}: {' '.join(str(exc).split())}"
        return None, text if len(text) <= LONGEST else text[:LONGEST - 1] + "…"


def split(runs, keys):
    """(current, others, why): the rows whose key is one of `keys` and the rest. Every row is current when keys is
    None or when no row's key is among them (then the keys were made by other library or plugin versions than the
    run's: why says so)."""
    if keys is None:
        return runs, runs.iloc[:0], None
    inside = runs["key"].isin(keys)
    if not inside.any():
        return runs, runs.iloc[:0], (f"none of the {len(runs)} stored cells is a cell of the last run's config as "
                                     "it expands here (other library or plugin versions than the run's?)")
    return runs[inside], runs[~inside], None
