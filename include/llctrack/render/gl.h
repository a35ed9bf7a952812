// The OpenGL API as llctrack's rendering code sees it: the core-profile
// declarations of <GL/glcorearb.h>, with prototypes, linked straight against
// the GL library of the backend, with no loader. libOSMesa exports the GL 3.3
// core entry points this code uses, but not every later one (e.g. not the
// direct-state-access glCreate*/glGetTextureSubImage): a new call must be
// checked with `nm -D libOSMesa.so` or fetched with OSMesaGetProcAddress.
// Include this, never <GL/gl.h>, in code that issues GL calls; only
// gl_context.cc talks to the context backend (OSMesa).
#pragma once

#ifndef GL_GLEXT_PROTOTYPES
#define GL_GLEXT_PROTOTYPES 1
#endif
#include <GL/glcorearb.h>
