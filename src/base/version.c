/* version.c - see version.h.  The Makefile passes PITCHLAB_GIT to this file only. */
#include "base/version.h"

#ifndef PITCHLAB_GIT
#define PITCHLAB_GIT "unknown"
#endif

const char *pitchlab_version(void) { return "0.1.0+" PITCHLAB_GIT; }
