/* str.h - string helpers the stages share. */
#ifndef PITCHLAB_STR_H
#define PITCHLAB_STR_H

/* A malloc'd copy of s, NULL when s is NULL or memory runs out (the caller tells the two
 * apart by s). */
char *str_dup(const char *s);

#endif
