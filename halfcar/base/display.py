"""Short text and HTML summaries of halfcar's objects (``__repr__`` and the
``_repr_html_`` notebooks show), and whether a stream is a terminal (where
progress lines go)."""

import html



def is_terminal(stream):
    """Whether ``stream`` is a terminal (a stream without ``isatty`` is not):
    progress lines are drawn there only, never into a pipe or a log file."""
    isatty = getattr(stream, "isatty", None)
    return bool(isatty is not None and isatty())

def html_table(title, rows):
    """A small two-column HTML table: ``title`` over ``(name, value)`` rows."""
    body = "".join(f"<tr><th style='text-align:left'>{html.escape(str(k))}</th>"
                   f"<td style='text-align:left'>{html.escape(str(v))}</td></tr>"
                   for k, v in rows)
    return (f"<table><caption style='text-align:left'><b>{html.escape(title)}</b>"
            f"</caption>{body}</table>")
