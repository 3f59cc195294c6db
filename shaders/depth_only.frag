// The depth pre-pass: no colour (gl.cpp masks it), only the depth of the nearest surface.
void main() {}
