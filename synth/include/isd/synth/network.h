// isd/synth/network.h — a parsed network file (the netlist of ../../docs/network-format.md).
#pragma once

#include <ginac/ginac.h>

#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace isd::synth {

/// Where something stands in a network file; line and column count from 1.
struct SourceLoc {
  std::string file;
  int line = 0;
  int column = 0;
};

/// A bad network file or a network the derivation cannot turn into an ODE.
/// what() is "FILE:LINE:COL: error: MESSAGE" when the location is known, else "FILE: error: MESSAGE".
class Error : public std::runtime_error {
 public:
  Error(SourceLoc loc, const std::string& message);
  const SourceLoc& loc() const { return loc_; }
  const std::string& message() const { return message_; }

 private:
  SourceLoc loc_;
  std::string message_;
};

struct Param {
  std::string name;
  GiNaC::symbol symbol;
  double value = 0;              ///< the default
  std::optional<double> lo, hi;  ///< both set, or neither: bounds make it a design variable
  SourceLoc loc;
};

/// Admittance: a linear one-port given by Y(s) = F/v (`admittance NAME A B Y = EXPR`), `law` is Y in
/// Network::s and the parameter symbols; derive() realises it with internal states.
enum class ElementKind { Mass, Spring, Damper, Inerter, Admittance };
/// "mass", "spring", "damper", "inerter" or "admittance", as in the file.
const char* element_kind_name(ElementKind k);

/// One element. For a mass `b` is empty and `a` is its node; the law is the mass.
/// For springs the law is F(x) in the element's deflection symbol `x`, for dampers F(v) in `v`,
/// for inerters the inertance b (F = b·(relative acceleration)). A linear `k = EXPR` / `c = EXPR`
/// is stored as the force law EXPR*x / EXPR*v, with `coefficient` = EXPR. For an admittance the law
/// is Y(s) in Network::s (`coefficient` unset).
struct Element {
  std::string name;
  ElementKind kind = ElementKind::Spring;
  std::string a, b;
  GiNaC::ex law;                         ///< force law (spring, damper) or coefficient (mass, inerter)
  std::optional<GiNaC::ex> coefficient;  ///< set when the file gave `k =` / `c =` / `b =` / a mass
  SourceLoc loc;
  SourceLoc a_loc, b_loc;     ///< where the statement names A (or a mass's NODE) and B
  SourceLoc coefficient_loc;  ///< where the coefficient's expression (an admittance's Y) starts
};

/// `lever NAME A B C D ratio = EXPR`: an ideal mechanical transformer (massless lever or rocker) with
/// x(C) − x(D) = n·(x(A) − x(B)); the force at A–B is n times the force at C–D (power is conserved).
struct Lever {
  std::string name;
  std::string a, b, c, d;
  GiNaC::ex ratio;  ///< n, in the parameter symbols
  SourceLoc loc;    ///< the statement
  SourceLoc a_loc, b_loc, c_loc, d_loc, ratio_loc;
};

/// `body NAME m = EXPR Iy = EXPR [Ix = EXPR]`: a rigid body in heave z (up), pitch θ (front up) and,
/// with Ix, roll φ (right side up), small angles (docs/network-format.md, "Rigid bodies"). Its
/// coordinates are generalised coordinates of the derivation, named body_coordinate() (bodies.cpp).
struct Body {
  std::string name;
  GiNaC::ex m, iy;
  std::optional<GiNaC::ex> ix;  ///< set when the body rolls
  SourceLoc loc;                ///< the statement
  SourceLoc name_loc, m_loc, iy_loc, ix_loc;
};

/// `point NODE BODY x = EXPR [y = EXPR]`: NODE is on BODY at x forward and y left of its centre of
/// mass, disp(NODE) = z + x·θ − y·φ. y is 0 when not given.
struct BodyPoint {
  std::string node, body;
  GiNaC::ex x, y;
  SourceLoc loc, node_loc, body_loc;
};

/// The generalised coordinates of a body: heave, pitch, roll.
enum class BodyAxis { Heave, Pitch, Roll };
/// The name of the derivation's node for one coordinate of body `body`: "BODY_heave", "BODY_pitch",
/// "BODY_roll" (its states are x_BODY_pitch, v_BODY_pitch, …; no node of the file may be so named).
std::string body_coordinate(const std::string& body, BodyAxis axis);

/// `slot NAME A B`: an empty one-port, to be filled (fill_slot(), `--fill NAME=FILE`) before derive().
struct Slot {
  std::string name;
  std::string a, b;
  SourceLoc loc;
};

/// A response. `expr` uses parameter symbols and the placeholders of Network::observable().
/// `weight = W` (docs/weightings.md): the output is expr passed through W(s), the product of
/// `weight` (each factor rational in Network::s and the parameters, proper, stable at the
/// defaults; a named weighting is its factors Hh, Hl, Ht, Hs, weightings.h). Empty: unweighted.
struct Output {
  std::string name;
  GiNaC::ex expr;
  SourceLoc loc;
  std::vector<GiNaC::ex> weight;
  std::string weight_text;  ///< W as written (a weighting's name or the expression)
  SourceLoc weight_loc;     ///< where W starts
  bool weighted() const { return !weight.empty(); }
};

/// `road NODE [delay = EXPR] [track = NAME]`: NODE's displacement is the profile of track NAME
/// (default: the one default track) delayed by EXPR seconds (default 0). EXPR may use the
/// parameters and Network::speed, the vehicle speed (docs/network-format.md).
struct RoadInput {
  std::string node;
  std::optional<GiNaC::ex> delay;  ///< unset: 0
  std::string track;               ///< kDefaultTrack when the statement names none
  SourceLoc loc;                   ///< of NODE
  SourceLoc delay_loc;             ///< of EXPR (when given)
};
/// The name of the track of roads that name none.
inline constexpr const char* kDefaultTrack = "default";

/// `force NAME NODE intensity = EXPR`: a white-noise force on NODE (acting on it in the positive
/// direction), two-sided intensity EXPR in N²·s: E[F(t) F(t+τ)] = EXPR·δ(τ).
struct ForceInput {
  std::string name;
  std::string node;
  GiNaC::ex intensity;
  SourceLoc loc;            ///< of NAME
  SourceLoc node_loc;       ///< of NODE
  SourceLoc intensity_loc;  ///< of EXPR
};

/// What an input prescribes at its node (`input NAME NODE QUANTITY …`): the node's displacement,
/// velocity or acceleration (a massless node), or a force on it (a node with inertia).
enum class InputQuantity { Disp, Vel, Acc, Force };
/// "disp", "vel", "acc", "force".
const char* input_quantity_name(InputQuantity q);

/// The generator of an input's signal (docs/inputs.md). Road: the random road of docs/road.md (a
/// `road` statement); White: white noise through a rational filter; the others are deterministic.
enum class SignalKind { Road, White, Step, Bump, Harmonic, Chirp, Table, Same };
/// "road", "white", "step", "bump", "harmonic", "chirp", "table", "same".
const char* signal_kind_name(SignalKind k);

/// One excitation: what (quantity), where (node) and how (the signal). Every `input` statement is
/// one, and so are the shorthands: `road NODE …` (Road, Disp, the road's delay) and
/// `force NAME NODE intensity = EXPR` (White, Force, `intensity`). Key expressions are in the
/// parameter symbols and Network::speed.
struct Input {
  std::string name;
  std::string node;
  InputQuantity quantity = InputQuantity::Disp;
  SignalKind kind = SignalKind::White;
  /// The keys as given (`amplitude`, `at`, `height`, `duration`, `frequency`, `phase`, `from`,
  /// `to`, `intensity`, `delay`; `filter` is H(s) in Network::s), defaults filled in.
  std::map<std::string, GiNaC::ex> keys;
  std::map<std::string, SourceLoc> key_locs;
  /// table: the file as written, the column read, and its samples (abscissa strictly increasing:
  /// time in s, or distance in m when `in_distance`).
  std::string table_file, table_column;
  bool in_distance = false;
  std::vector<double> table_x, table_y;
  /// same: the input whose signal this one repeats.
  std::string same;
  /// Index of its slot in the derivation: roads[slot] for a motion input (one per driven node), or
  /// forces[slot] for a force.
  size_t slot = 0;
  bool shorthand = false;  ///< from a `road` or `force` statement
  SourceLoc loc;           ///< of NAME (of NODE for a road)
  SourceLoc node_loc, kind_loc;
  /// Whether the signal is stochastic (road, white, or `same` of a stochastic one: resolved by the reader).
  bool stochastic = false;
};

/// The kind of quantity a placeholder symbol in an output expression stands for.
enum class ObservableKind { Disp, Vel, Acc, Force };
struct Observable {
  ObservableKind kind;
  /// a node name (disp, vel, acc), an element name (force), or for heave(BODY), pitch_vel(BODY), …
  /// the body's coordinate node body_coordinate(BODY, axis)
  std::string target;
};

/// What a name in a design-problem expression stands for: a parameter, rms(OUT) of this network,
/// or baseline(OUT) of the baseline network (docs/optimization.md).
struct ProblemRef {
  /// Hinf: hinf(OUT) / hinf(OUT, INPUT), the H∞ norm; Peak, Vdv, MeanSquare: peak(OUT), vdv(OUT),
  /// mean_square(OUT) over a simulation of the deterministic inputs (docs/optimization.md)
  enum Kind { Param, Rms, Baseline, Hinf, Peak, Vdv, MeanSquare };
  Kind kind = Param;
  std::string name;  ///< parameter or output name
  SourceLoc loc;     ///< where it is written (first mention)
  /// rms(OUT, IN, …): the inputs whose contributions count (track or force names, sorted, each
  /// once); empty: every input (the output's total RMS). hinf(OUT, IN): the one input the norm is
  /// from (empty: the only input). Always empty for Param and Baseline.
  std::vector<std::string> inputs;
};
using ProblemRefs = std::vector<std::pair<GiNaC::symbol, ProblemRef>>;

/// `objective NAME = EXPR` (minimised). `refs` holds the placeholder symbols of rms()/baseline().
struct ObjectiveStatement {
  std::string name;
  std::string text;  ///< EXPR as written
  GiNaC::ex expr;
  ProblemRefs refs;
  SourceLoc loc;  ///< of EXPR
};

/// `constraint LHS <= RHS` / `LHS >= RHS`.
struct ConstraintStatement {
  std::string text;  ///< the whole constraint as written
  bool less_equal = true;
  GiNaC::ex lhs, rhs;
  ProblemRefs refs;
  SourceLoc loc;
};

/// One file a network was read from (its bytes as read), or a fill applied to it (file "--fill SLOT",
/// text empty; the part's own sources follow it).
struct SourceText {
  std::string file;
  std::string text;
};

struct Network {
  std::string name;
  std::string file;           ///< the file name used in messages
  SourceLoc loc;              ///< the `network NAME` statement (messages about the whole network)
  std::vector<Param> params;  ///< in file order
  std::vector<Element> elements;
  std::vector<std::string> nodes;  ///< every node named, in order of first appearance (incl. ground, road)
  std::string road_node;           ///< the first road's node (roads[0].node), empty when there is no road
  SourceLoc road_loc;
  /// Every `road` statement in file order (roads[0] is road_node), and every `force` statement.
  std::vector<RoadInput> roads;
  std::vector<ForceInput> forces;
  /// Every excitation (docs/inputs.md): each `input` statement and each `road` / `force` shorthand,
  /// in file order. roads and forces above are the derivation's slots they drive (one road per
  /// driven node, one force slot per force input).
  std::vector<Input> inputs;
  /// True when some input is not a shorthand (an `input` statement or `--input`): the analyses then
  /// run every input through its signal (isd/sim/signals.h) rather than the road options alone.
  bool has_signal_inputs() const;
  const Input* find_input(const std::string& name) const;
  /// With signal inputs: the independent random signals, in the order the covariance reports each
  /// one's share of a variance (sim::RmsResult::input_variance, built by sim's signal generators):
  /// by first appearance in `inputs`, a `same` input belonging to the signal it repeats, every
  /// road of one track one signal (named after the track), a `white` input its own (named after
  /// it). These are the names rms(OUT, IN, …) takes for such a network.
  std::vector<std::string> stochastic_signals() const;
  /// The vehicle speed, usable in a road's delay only (`--speed` sets its value).
  GiNaC::symbol speed{"speed"};
  /// `port A B`: the file is a one-port between these nodes (both empty when there is no port).
  std::string port_a, port_b;
  SourceLoc port_loc;
  std::vector<Lever> levers;
  std::vector<Body> bodies;       ///< in file order
  std::vector<BodyPoint> points;  ///< in file order
  std::vector<Slot> slots;        ///< slots not yet filled
  std::vector<Output> outputs;
  /// The deflection / relative-velocity symbols used in force laws.
  GiNaC::symbol x{"x"}, v{"v"};
  /// The Laplace variable of admittance elements' Y(s).
  GiNaC::symbol s{"s"};
  /// Placeholder symbols used in outputs, e.g. "acc(body)" → symbol named "acc(body)".
  std::vector<std::pair<GiNaC::symbol, Observable>> observables;
  /// The design problem the file states (synth/problem.h): objectives, constraints, baseline FILE
  /// (as written; relative to the file's directory) and where that line is.
  std::vector<ObjectiveStatement> objectives;
  std::vector<ConstraintStatement> constraints;
  std::string baseline_file;
  SourceLoc baseline_loc;
  /// Every file the network was read from: the main file first, then each part (`use`, `--fill`) in
  /// the order read (synth/compose.h composition_text() keys caches with them).
  std::vector<SourceText> sources;

  const Param* find_param(const std::string& name) const;
  const Element* find_element(const std::string& name) const;
  const Body* find_body(const std::string& name) const;
  /// The point statement of `node`, or nullptr when the node is on no body.
  const BodyPoint* find_point(const std::string& node) const;
  bool has_node(const std::string& name) const;
  /// Whether `name` is the node of some `road` statement.
  bool is_road_node(const std::string& name) const;
  /// The track names in order of first appearance (the roads' track indices count in this order).
  std::vector<std::string> tracks() const;
  /// True when the network has more than one undelayed road: several roads, a delay, or a force
  /// input (the model table then carries the input metadata of isd/model.h, ABI 4).
  bool several_inputs() const;
  /// Names of the parameters with bounds (the design variables), in file order.
  std::vector<std::string> design_variables() const;
  /// GiNaC substitution list taking every parameter symbol to its default value.
  GiNaC::exmap defaults() const;
};

/// Checks that a network meant to be a vehicle model (not a port network for admittance()) can have
/// a stationary answer: no massless node other than ground and the road that only one element
/// touches (with "did you mean …" for a near node name), no massless node whose inerters all have
/// inertance 0 at the defaults. Throws Error at the offending statement. derive() calls it.
void check_determinacy(const Network& net);

/// Parse a network file. Throws Error with FILE:LINE:COL for any problem in the text.
Network parse_network_file(const std::string& path);
/// The text of a network file: a regular file of at most 16 MiB (support::kMaxInputBytes). Throws
/// Error (FILE: …) for a directory, a missing file, a FIFO or device, or an oversized file.
std::string read_network_file(const std::string& path);
/// Parse network text; `file` is the name used in messages.
Network parse_network(const std::string& text, const std::string& file = "<string>");

/// Adds inputs given outside the file (`--input "NAME NODE QUANTITY KIND …"`), each as if it were an
/// `input` statement at the end of the file, with "--input" as the file name in messages; an input
/// on a node that a `road` statement drives replaces that road (the road's own input is removed).
/// Table files are relative to the working directory. Throws Error. Records each text in
/// net.sources (the emission cache's key).
void add_inputs(Network& net, const std::vector<std::string>& statements);

}  // namespace isd::synth
