"""Wang's phase supervisor (sec. 4): planning on the geometry of sec. 4.1, and the state machine block."""
