"""Benchmark: the explorer's server-side time from a control change to new data.

One explorer page (a Bokeh document, as the server builds it for a tab) on
the reference sedan, a 5 s 2-DOF run at 1 kHz output over a 5 cm step. A
control change is timed from setting the slider's value (what the server
does when the browser's message arrives) to every view's data replaced:
the design checked, the exact run and its metrics, the residual-pitch sweep
over 41 speeds, the chart and its prediction, the scenario text, and the
document's change events serialised as the server's PATCH-DOC messages.
Each move is to a new value, as a dragged slider sends them: a speed (a new
road schedule each time) and a stiffness ratio (a new car each time: the
simulator assembles it). Target: <= 50 ms.

The JIT compile (a fresh process with an empty numba cache, the first
page's computation) is reported apart.

Prints the figures; writes ``results/benchmarks/explore.json``.

Run: ``python benchmarks/explore.py [--skip-cold]``
"""

import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import halfcar as hc  # noqa: E402
from benchmarks._common import cold_first_call, write_figures  # noqa: E402

MOVES = 60
TARGET_MS = 50.0


def page():
    """A document with one explorer page, and the list its change events go to."""
    from bokeh.document import Document

    from halfcar.explore.app import build_document
    from halfcar.explore.state import Design

    doc = Document()
    session = build_document(doc, Design())
    events = []
    doc.callbacks.on_change(events.append)
    return doc, session, events


def time_moves(doc, session, events, field, values):
    """Per move: total, the stages of the computation, the patch (ms)."""
    from bokeh.protocol import Protocol

    protocol = Protocol()
    slider = doc.get_model_by_name(field)
    rows = []
    for value in values:
        events.clear()
        t0 = time.perf_counter()
        slider.value = float(value)
        t1 = time.perf_counter()
        message = protocol.create("PATCH-DOC", list(events))
        # what the server writes to the websocket: the header, metadata and
        # content as JSON text and the arrays as binary buffers
        wire = sum(len(part) for part in (message.header_json, message.metadata_json,
                                          message.content_json))
        wire += sum(memoryview(buffer.data).nbytes for buffer in message.buffers)
        t2 = time.perf_counter()
        frame = session.frame
        assert frame is not None and getattr(frame.design, field) == value  # new data
        rows.append(dict(total=(t2 - t0) * 1e3, callback=(t1 - t0) * 1e3,
                         patch=(t2 - t1) * 1e3, bytes=wire,
                         **{k: v * 1e3 for k, v in frame.seconds.items()}))
    return rows


def summary(rows):
    out = {}
    for key in rows[0]:
        x = np.array([r[key] for r in rows], dtype=float)
        out[key] = dict(median=float(np.median(x)), p90=float(np.percentile(x, 90)),
                        best=float(x.min()))
    return out


def main():
    skip_cold = "--skip-cold" in sys.argv[1:]
    t0 = time.perf_counter()
    doc, session, events = page()  # warms (or loads) the kernels
    warm_s = time.perf_counter() - t0
    speeds = 28.0 + 0.5 * np.arange(1, MOVES + 1)          # km/h: a drag to the right
    ratios = 1.0 + 0.001 * np.arange(1, MOVES + 1)         # k2/k1: each a new car
    speed_moves = summary(time_moves(doc, session, events, "speed_kmh", speeds))
    ratio_moves = summary(time_moves(doc, session, events, "stiffness_ratio", ratios))
    compile_s = (None if skip_cold else cold_first_call(
        "from halfcar.explore.data import compute; from halfcar.explore.state import Design; "
        "compute(Design())"))
    figures = dict(
        case="reference sedan, 2-DOF, ideal dampers, 5 cm step, 5 s at dt = 1 ms; "
             f"{MOVES} moves each of speed and k2/k1",
        target_ms=TARGET_MS, speed_moves_ms=speed_moves, ratio_moves_ms=ratio_moves,
        first_page_in_this_process_s=warm_s, jit_compile_first_page_s=compile_s,
        machine=dict(python=platform.python_version(), processor=platform.processor(),
                     cpus=os.cpu_count()),
        versions=dict(halfcar=hc.__version__, numpy=np.__version__))
    print(figures["case"])
    for label, s in (("speed slider", speed_moves), ("k2/k1 slider", ratio_moves)):
        print(f"  {label}: control change -> new data {s['total']['median']:.1f} ms median, "
              f"{s['total']['p90']:.1f} ms p90, {s['total']['best']:.1f} ms best "
              f"(target <= {TARGET_MS:g} ms)")
        print(f"    run + metrics {s['run']['median']:.1f} ms, residual-pitch sweep "
              f"{s['curve']['median']:.1f} ms, chart + prediction {s['chart']['median']:.1f} ms,"
              f" PATCH-DOC {s['patch']['median']:.1f} ms ({s['bytes']['median'] / 1e3:.0f} kB)")
    print(f"  first page in this process (kernels from numba's cache): {warm_s:.2f} s")
    if compile_s is not None:
        print(f"  JIT compile + first page, empty numba cache: {compile_s:.1f} s")
    write_figures("explore", figures)


if __name__ == "__main__":
    main()
