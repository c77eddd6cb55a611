"""The physical model, as validated frozen objects: the body (:mod:`.vehicle`),
its suspensions (:mod:`.suspension`) with dampers (:mod:`.damper`), wheels on
push-only tyres (:mod:`.wheel`) and bump stops (:mod:`.bump_stop`); the road
(:mod:`.road`); the car's normal modes (:mod:`.modes`). SI units."""
