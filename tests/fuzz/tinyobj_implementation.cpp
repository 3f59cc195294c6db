// tinyobjloader's implementation, compiled into the fuzz target so that the sanitizers and the
// fuzzer's coverage see inside it.
#define TINYOBJLOADER_IMPLEMENTATION
#include <tiny_obj_loader.h>
