"""One Markdown table of the demo's comparisons: a header from (key, heading) columns, a row per
dict, numbers to three significant digits, None as "-"."""


def fmt(v, nd=3):
    if v is None:
        return "-"
    if isinstance(v, (str, int)) and not isinstance(v, bool):
        return str(v)
    return f"{v:.{nd}g}"


def table(columns, rows):
    out = ["| " + " | ".join(h for _, h in columns) + " |", "|" + "---|" * len(columns)]
    out += ["| " + " | ".join(fmt(r[k]) for k, _ in columns) + " |" for r in rows]
    return out
