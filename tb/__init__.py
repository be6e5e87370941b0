"""The cocotb testbenches of the tanspace cores, a package so that its parts import by
name (``tb.streams``, ``tb.bench``...): the stream parts, the bench around one DUT,
stimulus per family, functional coverage, the test bodies every core shares, and the
pytest side that builds each (simulator, core, format set) and runs a test module."""
