// isd/synth/chain.h — generated chain networks of any length, for the derivation's benchmark and for
// tests that need a network far larger than the shipped ones (docs/derivation.md, "Cost").
#pragma once

#include <cstddef>
#include <string>

namespace isd::synth {

/// How each link of a chain carries its inerter.
enum class ChainInerter {
  Parallel,  ///< the inerter beside the spring and the damper: M couples neighbouring masses
  Series,    ///< an inerter–damper branch in series (a massless node `mid<i>`), as in series_isd
};

/// The text of a network file: masses M1 … Mn on nodes n1 … nn, n1 on the road through a tyre spring
/// `tyre` (k0), and between n(i−1) and n(i) (i = 2 … n) a spring k<i>, a damper c<i> and an inerter
/// b<i> (with ChainInerter::Series, b<i> from n(i−1) to mid<i> and a damper cb<i> from mid<i> to n(i)).
/// Parameters m<i>, k<i>, c<i>, b<i> (and cb<i>) with distinct defaults, the link ones with bounds.
/// Outputs: `top` = acc(n<n>), `defl` = disp(n<n>) − disp(n1), `tyre` = force(tyre).
std::string chain_network_text(size_t masses, ChainInerter inerter = ChainInerter::Parallel);

/// The text of a shear building of `storeys` floors f1 … f<n> (masses M<i> = m<i>) on a moving base
/// (the road node `base`, the ground motion): between every two floors, and between f1 and the base,
/// a spring k<i>, a damper c<i> and an inerter b<i> (the inerter-based building of TID/TMDI studies).
/// Distinct parameter defaults per storey. Outputs: `top` = acc(f<n>), `drift` = disp(f<n>) −
/// disp(f<n−1>) (disp(f1) for one storey), `base_shear` = force(k1) + force(c1) + force(b1).
std::string shear_building_network_text(size_t storeys);

/// The text of a quarter car (body on a spring, damper and inerter over a wheel on a tyre) whose
/// suspension stiffness is the sum of `params` parameters p1 … p<params>, each with its own line:
/// the cost of the parameter handling alone, the network staying four states.
std::string many_parameters_network_text(size_t params);

}  // namespace isd::synth
