// The engine's geometry helpers are public (planes, evaluation and tests use them too): this
// internal header only forwards to egomap/geometry.h so engine sources can include either.
#pragma once
#include "egomap/geometry.h"
