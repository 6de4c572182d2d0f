"""Physics-free numerical core: DOP853 with dense output, event location, status codes."""
