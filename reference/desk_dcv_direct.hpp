#pragma once
// Seed 003 §4.2 written as printed: for every position i, sum the 2s+1 codes i-s..i+s anew
// (O(n·s)); the library's sliding pass (blobs/chain_code.hpp) must give the same vectors.
#include <cstdint>
#include <vector>

#include "handsight/blobs/chain_code.hpp"

namespace handsight::reference {

void dcv_direct(const std::vector<uint8_t>& codes, int s, std::vector<Dcv>& out);
/// The smallest-norm position passing the seed's criteria, by the direct formula; -1 if none.
int fingertip_direct(const std::vector<uint8_t>& codes, const FingertipCriteria& c, std::vector<Dcv>& scratch);

}  // namespace handsight::reference
