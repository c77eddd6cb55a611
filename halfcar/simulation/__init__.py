"""From a model to its exact motion: the switching elements of a car
(:mod:`.elements`), their kernel tables (:mod:`.assembly`), the simulator that
owns one car's compiled form and runs the kernel (:mod:`.simulator`), and the
one result object (:mod:`.result`)."""
