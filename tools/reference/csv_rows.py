"""The reference scripts' CSV writer: rows of dicts, one column per key of the first row,
integers as they are and floats to 12 significant digits (what the Rust reference tests read)."""


def write_rows(path, rows):
    """Write `rows` (a list of dicts with the same keys) to `path` as CSV with a header."""
    keys = list(rows[0])
    with open(path, "w") as f:
        f.write(",".join(keys) + "\n")
        for r in rows:
            f.write(",".join(str(r[k]) if isinstance(r[k], int) else "%.12g" % r[k] for k in keys) + "\n")
