// The face-pair pipeline (morph::register_face_pair, behind `gcmap morph` and gcmap.morph_faces).
#include <gtest/gtest.h>

#include "gcmap/morph/register_face_pair.hpp"
#include "test_support.hpp"

using namespace gcmap;
