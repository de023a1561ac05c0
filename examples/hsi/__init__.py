"""Structures that carry the walker FMU: the shared pieces of the examples.

`pedestrian`: one walker FMU instance (fmpy, FMI 2.0 or 3.0) stepped by a master;
`cosim`: the one master loop (walkers on any structure with motion, loads and
advance) and one walker's crossing of a span;
`modal_bridge`: a simply supported footbridge as vertical and lateral sine modes, and
one pedestrian's crossing with or without the deck's motion fed back.
Import as `hsi` with examples/ on sys.path."""
