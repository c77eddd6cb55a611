"""In and out: scenario files (:mod:`.scenario`) read as text
(:mod:`.textfiles`), results files (:mod:`.hdf5`), tables for pandas, xarray
and CSV (:mod:`.frames`), figures (:mod:`.plots`), the paper-check document
(:mod:`.report`), result sets published whole (:mod:`.publish`), and
optimisations: their results files (:mod:`.optimum`) and figures
(:mod:`.optimize_plots`)."""
