// Detail of the Delaunay3 implementation files (kernels/delaunay3.cpp, insertion;
// kernels/delaunay3_remove.cpp, removal and motion): the short names both use for the tet
// storage of delaunay3.hpp, so that they read and mark neighbour references alike.
// Aliases and constants only: nothing here changes the code either file compiles to.
#pragma once

#include "sharpmesh/kernels/delaunay3.hpp"

#include <cstdint>

namespace sharpmesh::detail::d3 {

using VertexId = Delaunay3::VertexId;
using TetId = Delaunay3::TetId;
using Tet = Delaunay3::Tet;
constexpr VertexId kInf = Delaunay3::kInfinite;
constexpr std::uint32_t kMask = Delaunay3::kRefMask;   // tet*4 + face of a neighbour reference
constexpr std::uint32_t kMark = ~Delaunay3::kRefMask;  // its top bit: a scratch mark

}  // namespace sharpmesh::detail::d3
