"""Instruments as small compiled state machines the engine calls: the sampled PI Z
controller (pi) and the deflection noise (noise). The lock-in's filters are engine
states (engine.system.lowpass_rhs / lockin_rhs). Kernels take and return floats and
arrays and never allocate; each module documents its state and parameter layout."""
