"""Cell keys as integers: trace rows (millions of them) find their run by its position in the runs table and carry
their key as a category of the runs' keys, so that joins and sorts over them cost integers, not strings."""
import numpy as np
import pandas as pd


def rows_of(keys, runs):
    """The position in runs of each key's row (-1 where runs has none), as an int32 array (millions of trace rows);
    each distinct key is looked up once."""
    keys = pd.Series(keys).astype("category")
    at = np.append(pd.Index(runs["key"]).get_indexer(keys.cat.categories), -1).astype(np.int32)  # code -1 -> -1
    return at[keys.cat.codes.to_numpy()]


def keys_at(rows, runs):
    """The keys of the runs rows at positions `rows`, as a Categorical over the keys of runs."""
    return pd.Categorical.from_codes(rows, dtype=pd.CategoricalDtype(runs["key"]))


def taken(column, rows):
    """A runs column at positions `rows` (text as categories, each distinct value stored once), index 0..k-1."""
    text = column.dtype == object or pd.api.types.is_string_dtype(column.dtype)
    return (column.astype("category") if text else column).take(rows).reset_index(drop=True)
