/* SPDX-License-Identifier: GPL-2.0-or-later
 * Texture stack compiled per material.  Placeholder until the texture module lands. */
#ifndef TEXTURE_H
#define TEXTURE_H

#include "scene.h"

typedef struct TexStack TexStack;

#endif
