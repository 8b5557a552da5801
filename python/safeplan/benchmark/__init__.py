"""The randomized safety benchmark behind ``safeplan bench safety``: a seeded scene generator
(``scenes``), the planners by name (``planners``), the dense re-measure of a path
(``measure``), the per-scene runner on a process pool or a Ray cluster (``runner``) and the
statistics (``table``). Part of the library: the command in ``cli/bench/safety.py`` is its face.
"""
