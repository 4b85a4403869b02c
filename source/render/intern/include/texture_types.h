/* SPDX-License-Identifier: GPL-2.0-or-later
 * Procedural textures (BI's Tex).  Placeholder until the texture module lands. */
#ifndef TEXTURE_TYPES_H
#define TEXTURE_TYPES_H

#include "RE_types.h"

typedef struct Tex {
  char name[RE_MAX_NAME];
  int type;
} Tex;

#endif
