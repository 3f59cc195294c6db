// The geometry pass of a deferred frame: each pixel's nearest face, as its index in the faces
// buffer plus one (0 is no face), into the target's face-id layer (renderer.h).
layout(location = 0) out uint face_id_out;
void main() { face_id_out = uint(gl_PrimitiveID) + 1u; }
