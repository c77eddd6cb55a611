"""Standards the model is measured against: ISO 2631-1 whole-body vibration
weighting and comfort (:mod:`.iso2631`), ISO 8608 road profiles (:mod:`.iso8608`)."""
