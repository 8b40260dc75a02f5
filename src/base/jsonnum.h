/* jsonnum.h - the JSON number lists the database keeps in text columns (force_platform's
 * channels, corners, origin and calibration matrix): written by the importer, read back by
 * the kinematics stage.  A list is a flat JSON array of numbers, a non-finite value stored as
 * null ("[1,-0.5,null]"). */
#ifndef PITCHLAB_JSONNUM_H
#define PITCHLAB_JSONNUM_H
#include <stddef.h>

#include "base/sbuf.h"

/* Appends the n values of v to b as a JSON array (%.17g, so that the text reads back to the
 * same doubles; null for a non-finite value). */
void jsonnum_write(sbuf *b, const double *v, size_t n);

/* Reads the numbers of a JSON array (nested arrays are read in order, as if flat) into out,
 * at most cap of them; null reads as NaN.  Returns how many were read, 0 for NULL text.  Any
 * other text between the numbers is passed over. */
size_t jsonnum_read(const char *text, double *out, size_t cap);

#endif
