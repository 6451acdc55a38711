// What the tool checks about its output files before it does any work (docs/tool.md,
// "Outputs and inputs"): that none of them is one of the input files, and that each can
// be created. So a run never writes over its input, and a bad output path is reported at
// once rather than after a long meshing run.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace sharpmesh::cli {

// True when the two paths name the same file: the same inode when both exist (hard and
// symbolic links included), else the same normalised absolute path.
bool same_file(const std::string& a, const std::string& b);

// The input file among `inputs` that one of `outputs` would overwrite, as the pair
// (output, input); empty strings when there is none.
std::pair<std::string, std::string> overwritten_input(const std::vector<std::string>& outputs,
                                                      const std::vector<std::string>& inputs);

// TetGen's name for the next mesh of `stem`: "p" -> "p.1", "p.1" -> "p.2" (TetGen writes
// p.1.node for the input p.node, p.2.node for p.1.node).
std::string next_tetgen_prefix(const std::string& stem);

// Throws OutputError (exit 2) naming the file and the reason when an output cannot be
// created: its directory is missing, is not a directory or is not writable, or the file
// is a directory.
void check_can_write(const std::vector<std::string>& outputs);

}  // namespace sharpmesh::cli
