// The OpenGL API as llctrack's rendering code sees it: the core-profile
// declarations of <GL/glcorearb.h>, with prototypes, linked straight against
// the GL library of the backend (libOSMesa exports every GL 4.5 core entry
// point, so no loader is needed). Include this, never <GL/gl.h>, in code that
// issues GL calls; only gl_context.cc talks to the context backend (OSMesa).
#pragma once

#ifndef GL_GLEXT_PROTOTYPES
#define GL_GLEXT_PROTOTYPES 1
#endif
#include <GL/glcorearb.h>
