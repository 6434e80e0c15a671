# The OpenGL 4.5 compute backend (being built).
