"""What is computed from the model and its motion: the paper's analytic chart
(:mod:`.chart`), the flat-ride metrics (:mod:`.flat_ride`), sweeps
(:mod:`.sweep`; on a Dask cluster :mod:`.cluster_sweep`, over the
resumable index-range tasks of :mod:`.distributed`) and the chart check on
them (:mod:`.chart_check`), the smart
suspension's drive (:mod:`.drive`), ride comfort (:mod:`.comfort`), the
frequency response (:mod:`.frequency`), the paper's claims checked
(:mod:`.paper_check`), and design optimisation on the batch evaluator
(:mod:`.optimize`)."""
