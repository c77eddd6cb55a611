"""Leaf utilities every layer may use: checks of user input with messages that
name the parameter, its value, unit and range (:mod:`.validate`), and the
exceptions besides ``ValueError`` (:mod:`.errors`). Imports nothing of halfcar."""
