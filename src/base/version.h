/* version.h - the version string results record ("0.1.0" plus the git commit the binary
 * was built from, when the build had git). */
#ifndef PITCHLAB_VERSION_H
#define PITCHLAB_VERSION_H
const char *pitchlab_version(void);
#endif
