// Every class of network-file error, with the exact `FILE:LINE:COL: error: MESSAGE` text.
#include "synth_test_util.h"

namespace isd::synth::test {
namespace {

std::string error_of(const std::string& text) {
  try {
    parse_network(text, "bad.isd");
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

// A valid prefix: network line, a parameter, one spring (nodes p, ground) and the road.
const std::string kHead = "network n\nparam k = 1\nspring s p ground k = k\nroad p\n";

struct Case {
  const char* name;
  std::string text;
  std::string message;
};

class ParserErrors : public ::testing::TestWithParam<Case> {};

TEST_P(ParserErrors, ExactMessage) { EXPECT_EQ(error_of(GetParam().text), GetParam().message); }

const Case kCases[] = {
    {"EmptyFile", "", "bad.isd:1:1: error: empty network file (expected 'network NAME')"},
    {"OnlyComments", "# nothing\n\n   \n", "bad.isd:1:1: error: empty network file (expected 'network NAME')"},
    {"NetworkNotFirst", "param k = 1\nnetwork n\n",
     "bad.isd:1:1: error: expected 'network NAME' as the first statement, found 'param'"},
    {"SecondNetwork", kHead + "network m\n",
     "bad.isd:5:1: error: a second 'network' statement (the first is at line 1)"},
    {"NetworkWithoutName", "network\n", "bad.isd:1:8: error: 'network' is missing NAME (expected 'network NAME')"},
    {"NetworkExtraToken", "network a b\n", "bad.isd:1:11: error: unexpected 'b' after 'network NAME'"},
    {"InvalidName", "network 9lives\n",
     "bad.isd:1:9: error: invalid name '9lives' (names are letters, digits and '_', not starting with a digit)"},
    {"UnknownStatement", kHead + "  spirng t p ground k = k\n",
     "bad.isd:5:3: error: unknown statement 'spirng' (expected network, param, mass, spring, damper, inerter, "
     "admittance, lever, body, point, road, port, use, slot, output, objective, constraint, baseline, force or input)"},
    // Admittance elements: Y must be a rational function of s, improper by at most one degree.
    {"AdmittanceImproper", kHead + "admittance y p ground Y = k*s^2\n",
     "bad.isd:5:27: error: improper admittance 'y': the numerator has degree 2 in s, the denominator 0 (at most one "
     "more is allowed: b*s is an inerter; a higher power of s would need derivatives of the acceleration)"},
    {"AdmittanceImproperQuotient", kHead + "admittance y p ground Y = (s^3 + k)/(s + 1)\n",
     "bad.isd:5:27: error: improper admittance 'y': the numerator has degree 3 in s, the denominator 1 (at most one "
     "more is allowed: b*s is an inerter; a higher power of s would need derivatives of the acceleration)"},
    {"AdmittanceSqrtOfS", kHead + "admittance y p ground Y = k + sqrt(s)\n",
     "bad.isd:5:31: error: 'sqrt' of an expression in s: an admittance must be a rational function of s"},
    {"AdmittanceExpOfS", kHead + "admittance y p ground Y = k*exp(-s*k)\n",
     "bad.isd:5:29: error: 'exp' of an expression in s: an admittance must be a rational function of s"},
    {"AdmittanceFractionalPower", kHead + "admittance y p ground Y = k*s^0.5\n",
     "bad.isd:5:30: error: non-integer power of an expression in s: an admittance must be a rational function of s"},
    {"AdmittanceSymbolicPower", kHead + "admittance y p ground Y = (1 + s)^k\n",
     "bad.isd:5:34: error: non-integer power of an expression in s: an admittance must be a rational function of s"},
    {"AdmittanceSInExponent", kHead + "admittance y p ground Y = k^s\n",
     "bad.isd:5:28: error: 's' in an exponent: an admittance must be a rational function of s"},
    {"AdmittanceZeroDenominator", kHead + "admittance y p ground Y = k/((s + 1)^2 - s^2 - 2*s - 1)\n",
     "bad.isd:5:27: error: the denominator of admittance 'y' is identically zero"},
    {"AdmittanceIdenticallyZero", kHead + "admittance y p ground Y = k*s - s*k\n",
     "bad.isd:5:27: error: admittance 'y' is identically zero (the element carries no force; remove it)"},
    {"AdmittanceWithoutY", kHead + "admittance y p ground k = k\n",
     "bad.isd:5:23: error: expected 'Y =', found 'k' (expected 'admittance NAME A B Y = EXPR')"},
    {"LaplaceVariableOutsideAdmittance", kHead + "spring t p ground F = k*s*x\n",
     "bad.isd:5:25: error: 's' (the Laplace variable) can only be used in an admittance's 'Y = ...'"},
    {"MassMissingExpr", kHead + "mass body p\n",
     "bad.isd:5:12: error: 'mass' is missing EXPR (expected 'mass NAME NODE EXPR')"},
    {"SpringMissingLaw", kHead + "spring t p ground\n",
     "bad.isd:5:18: error: 'spring' is missing its law (expected 'spring NAME A B k = EXPR  or  spring NAME A B F = "
     "EXPR')"},
    {"InerterWithForceLaw", kHead + "inerter i p ground F = k*x\n",
     "bad.isd:5:20: error: expected 'b =', found 'F' (expected 'inerter NAME A B b = EXPR')"},
    {"SpringWrongCoefficient", kHead + "spring t p ground c = k\n",
     "bad.isd:5:19: error: expected 'k =' or 'F =', found 'c' (expected 'spring NAME A B k = EXPR  or  spring NAME A B "
     "F = EXPR')"},
    {"MissingEquals", kHead + "output y disp(p)\n",
     "bad.isd:5:10: error: expected '=' (expected 'output NAME = EXPR [weight = W]')"},
    {"RoadExtraToken", "network n\nparam k = 1\nspring s p ground k = k\nroad p q\n",
     "bad.isd:4:8: error: unexpected 'q' in 'road' (expected 'road NODE [delay = EXPR] [track = NAME]')"},
    {"DuplicateParam", kHead + "param k = 2\n",
     "bad.isd:5:7: error: duplicate parameter 'k' (first defined at line 2)"},
    {"DuplicateElement", kHead + "damper s p ground c = k\n",
     "bad.isd:5:8: error: duplicate element 's' (first defined at line 3)"},
    {"DuplicateOutput", kHead + "output y = disp(p)\noutput y = vel(p)\n",
     "bad.isd:6:8: error: duplicate output 'y' (first defined at line 5)"},
    {"ReservedParamName", kHead + "param x = 1\n", "bad.isd:5:7: error: 'x' is reserved and cannot name a parameter"},
    {"UndefinedParameter", kHead + "damper d p ground c = 2*kk\n",
     "bad.isd:5:25: error: unknown parameter 'kk' (did you mean 'k'?)"},
    {"UnknownFunction", kHead + "damper d p ground c = cosh(k)\n", "bad.isd:5:23: error: unknown function 'cosh'"},
    // Non-smooth functions (issue 15): arity, their contexts, and the unknown ones next to them.
    {"MaxOneArgument", kHead + "damper d p ground F = max(v)\n",
     "bad.isd:5:28: error: the function 'max' takes two arguments, found 1"},
    {"MinThreeArguments", kHead + "damper d p ground F = min(v, 1, 2)\n",
     "bad.isd:5:31: error: the function 'min' takes two arguments, found more"},
    {"AbsTwoArguments", kHead + "spring t p ground F = abs(x, 1)\n",
     "bad.isd:5:28: error: the function 'abs' takes one argument, found more"},
    {"SignNoArgument", kHead + "spring t p ground F = sign()\n",
     "bad.isd:5:28: error: the function 'sign' takes one argument: expected an argument"},
    {"MaxMissingSecond", kHead + "damper d p ground F = max(v, )\n",
     "bad.isd:5:30: error: the function 'max' takes two arguments: expected an argument"},
    {"MaxWithoutParenthesis", kHead + "damper d p ground F = max * v\n",
     "bad.isd:5:27: error: expected '(' after the function 'max'"},
    {"AbsInACoefficient", kHead + "damper d p ground c = abs(k)\n",
     "bad.isd:5:23: error: the function 'abs' can only be used in a force law 'F = ...' or an output"},
    {"UnknownFunctionSgn", kHead + "damper d p ground F = sgn(v)\n", "bad.isd:5:23: error: unknown function 'sgn'"},
    {"ReservedParamNameMax", kHead + "param max = 1\n",
     "bad.isd:5:7: error: 'max' is reserved and cannot name a parameter"},
    {"BadNumberGlued", kHead + "damper d p ground c = 2k\n",
     "bad.isd:5:24: error: unknown unit 'k' (units: N m s kg rad Hz with prefixes k M m µ u n)"},
    {"BadNumberTwoPoints", kHead + "damper d p ground c = 1.2.3\n", "bad.isd:5:23: error: bad number '1.2.3'"},
    {"BadNumberExponent", kHead + "damper d p ground c = 1e+\n", "bad.isd:5:23: error: bad number '1e+'"},
    {"NumberOutOfRange", kHead + "damper d p ground c = 1e999\n", "bad.isd:5:23: error: number out of range '1e999'"},
    {"BadParamValue", "network n\nparam k = 1.5x\n",
     "bad.isd:2:14: error: unknown unit 'x' (units: N m s kg rad Hz with prefixes k M m µ u n)"},
    {"ParamValueNotANumber", "network n\nparam k = 1\nparam j = k\n",
     "bad.isd:3:11: error: expected a number, found 'k' (parameter values and bounds are numbers)"},
    {"DoesNotParseTrailingOperator", kHead + "damper d p ground c = k *\n",
     "bad.isd:5:26: error: expected an operand at the end of the expression"},
    {"DoesNotParseTwoOperands", kHead + "damper d p ground c = k k\n",
     "bad.isd:5:25: error: unexpected 'k' (expected an operator)"},
    {"DoesNotParseDoubleOperator", kHead + "damper d p ground c = k * / k\n",
     "bad.isd:5:27: error: expected an operand, found '/'"},
    {"UnexpectedCharacter", kHead + "damper d p ground c = k % 2\n", "bad.isd:5:25: error: unexpected character '%'"},
    {"UnclosedParenthesis", kHead + "damper d p ground c = (k * (2 + k)\n",
     "bad.isd:5:23: error: unbalanced parentheses: '(' is never closed"},
    {"StrayClosingParenthesis", kHead + "damper d p ground c = k * 2) + (1\n",
     "bad.isd:5:28: error: unbalanced parentheses: ')' without '('"},
    {"DeflectionOutsideSpringLaw", kHead + "damper d p ground F = k*x\n",
     "bad.isd:5:25: error: 'x' (the deflection) can only be used in a spring's force law 'F = ...'"},
    {"DeflectionInLinearSpring", kHead + "spring t p ground k = k*x\n",
     "bad.isd:5:25: error: 'x' (the deflection) can only be used in a spring's force law 'F = ...'"},
    {"VelocityOutsideDamperLaw", kHead + "spring t p ground F = k*v\n",
     "bad.isd:5:25: error: 'v' (the relative velocity) can only be used in a damper's force law 'F = ...'"},
    {"ObservableOutsideOutput", kHead + "mass body p disp(p)\n",
     "bad.isd:5:13: error: 'disp(...)' can only be used in an output"},
    {"UnknownNodeInOutput", kHead + "output y = disp(p) - vel(nowhere)\n",
     "bad.isd:5:26: error: unknown node 'nowhere' (no element mentions it)"},
    {"UnknownElementInOutput", kHead + "output y = force(t)\n", "bad.isd:5:18: error: unknown element 't'"},
    {"ObservableWithoutArgument", kHead + "output y = acc + 1\n", "bad.isd:5:16: error: expected '(' after 'acc'"},
    {"MissingRoad", "network n\nparam k = 1\nspring s p ground k = k\n",
     "bad.isd:1:1: error: network 'n' has no input (name the node the road drives: 'road NODE', or add an 'input', "
     "docs/inputs.md)"},
    // Issue #16: several roads are allowed, each node once; delays and force inputs.
    {"SecondRoadOnGround", kHead + "road ground\n",
     "bad.isd:5:6: error: the road cannot be 'ground' (ground is fixed)"},
    {"DuplicateRoadNode", kHead + "road p delay = 1\n",
     "bad.isd:5:6: error: duplicate road node 'p' (a 'road' statement at line 4 names it already)"},
    {"SecondRoadUnknownNode", kHead + "road r delay = 1\n",
     "bad.isd:5:6: error: unknown node 'r' in 'road' (nodes are introduced by elements)"},
    {"NegativeDelay", kHead + "spring t r ground k = k\nroad r delay = 1 - 3/speed*20\n",
     "bad.isd:6:16: error: the delay of road 'r' is -2 s at the parameters' defaults and speed 20 m/s; a delay must be "
     "finite and not negative"},
    {"DelayWithoutExpression", kHead + "spring t r ground k = k\nroad r delay =   track = left\n",
     "bad.isd:6:18: error: 'road' is missing the delay EXPR (expected 'road NODE [delay = EXPR] [track = NAME]')"},
    {"DelayUnknownName", kHead + "spring t r ground k = k\nroad r delay = L/speed\n",
     "bad.isd:6:16: error: unknown parameter 'L' (known: k, speed)"},
    {"RoadUnknownClause", kHead + "spring t r ground k = k\nroad r lag = 1\n",
     "bad.isd:6:8: error: unexpected 'lag' in 'road' (expected 'road NODE [delay = EXPR] [track = NAME]')"},
    {"RoadSecondTrack", kHead + "spring t r ground k = k\nroad r track = a track = b\n",
     "bad.isd:6:18: error: a second 'track' in 'road'"},
    {"SpeedOutsideDelay", kHead + "mass body p2 k\nspring t p2 p k = k\nforce load p2 intensity = 2*speed\n",
     "bad.isd:7:29: error: 'speed' (the vehicle speed) may be used only in a road's delay, not in the intensity of "
     "force 'load'"},
    {"SpeedInCoefficient", kHead + "damper d p ground c = speed\n",
     "bad.isd:5:23: error: unknown parameter 'speed' (known: k)"},
    {"ForceUnknownNode", kHead + "force load nowhere intensity = 1\n",
     "bad.isd:5:12: error: unknown node 'nowhere' in 'force' (nodes are introduced by elements)"},
    {"ForceOnRoad", kHead + "force load p intensity = 1\n",
     "bad.isd:5:12: error: a force cannot act on the road node 'p' (its motion is prescribed)"},
    {"ForceOnGround", kHead + "force load ground intensity = 1\n",
     "bad.isd:5:12: error: a force cannot act on 'ground' (ground is fixed)"},
    {"ZeroForceIntensity", kHead + "mass body p2 k\nspring t p2 p k = k\nforce load p2 intensity = k - 1\n",
     "bad.isd:7:27: error: the intensity of force 'load' is 0 N²·s at the parameters' defaults; it must be positive "
     "and finite"},
    {"ForceWithoutIntensity", kHead + "force load p\n",
     "bad.isd:5:13: error: expected 'intensity =' (expected 'force NAME NODE intensity = EXPR')"},
    {"DuplicateForce",
     kHead + "mass body p2 k\nspring t p2 p k = k\nforce f p2 intensity = 1\nforce f p2 intensity = 2\n",
     "bad.isd:8:7: error: duplicate force 'f' (first defined at line 7)"},
    {"RoadOnGround", "network n\nroad ground\n", "bad.isd:2:6: error: the road cannot be 'ground' (ground is fixed)"},
    {"RoadUnknownNode", "network n\nparam k = 1\nspring s p ground k = k\nroad r\n",
     "bad.isd:4:6: error: unknown node 'r' in 'road' (nodes are introduced by elements)"},
    {"BoundsReversed", "network n\nparam k = 1 [3, 0]\n",
     "bad.isd:2:14: error: lower bound 3 of 'k' is above its upper bound 0"},
    {"DefaultOutsideBounds", "network n\nparam k = 5 [0, 3]\n",
     "bad.isd:2:11: error: default 5 of 'k' is outside its bounds [0, 3]"},
    {"BoundsWithoutComma", "network n\nparam k = 1 [0 3]\n",
     "bad.isd:2:14: error: expected '[LO, HI]': bounds are two numbers separated by ','"},
    {"BoundsUnclosed", "network n\nparam k = 1 [0, 3\n", "bad.isd:2:18: error: expected ']' to close the bounds"},
    {"BoundsMissingHigh", "network n\nparam k = 1 [0, ]\n", "bad.isd:2:16: error: missing HI in '[LO, HI]'"},
    {"TextAfterBounds", "network n\nparam k = 1 [0, 3] extra\n",
     "bad.isd:2:20: error: unexpected text after the bounds '[LO, HI]'"},
    {"MassOnGround", "network n\nparam m = 1\nmass body ground m\nspring s p ground k = m\nroad p\n",
     "bad.isd:3:11: error: a mass cannot sit on 'ground' (ground is fixed)"},
    {"MassOnRoad", kHead + "mass body p k\n",
     "bad.isd:5:11: error: a mass cannot sit on the road node 'p' (its motion is prescribed)"},
    {"ElementToItself", kHead + "damper d p p c = k\n", "bad.isd:5:12: error: element 'd' connects node 'p' to itself"},
    {"NulByte", std::string("network n\nparam k = 1\0\n", 22),
     "bad.isd:2:12: error: NUL byte in the file (is it a text file?)"},
    {"InvalidUtf8", "network n\n# caf\xc3\n", "bad.isd:2:6: error: invalid UTF-8 byte (is it a text file?)"},
    {"OverlongUtf8", "network n\nparam k = 1 # \xc0\xaf\n",
     "bad.isd:2:15: error: invalid UTF-8 byte (is it a text file?)"},
    {"NonAsciiInExpression", kHead + "damper d p ground c = k\xc2\xb7k\n",
     "bad.isd:5:24: error: unexpected character '\\xc2'"},
    {"PowerTooLarge", kHead + "damper d p ground c = 9^9^9\n",
     "bad.isd:5:24: error: power too large: the number would have about 1.29011e+09 bits"},
    {"DegreeTooLarge", kHead + "spring t p ground F = (x + k)^1000\n",
     "bad.isd:5:30: error: power too large: degree 1000 (the limit is 100)"},
    {"DivisionByZeroInConstant", kHead + "damper d p ground c = k/(1 - 1)\n",
     "bad.isd:5:23: error: cannot evaluate expression: power::eval(): division by zero"},
    // Issue #12 item 10 / #13: unphysical coefficients at the parameters' defaults.
    {"NegativeMassLiteralPassedTheParser", kHead + "mass body q -320\nspring t q p k = k\n",
     "bad.isd:5:13: error: mass 'body' is -320 at the parameters' defaults; a mass must be positive"},
    {"ZeroMassDefault", "network n\nparam m = 0\nmass body q m\nspring t q p k = 1\nroad p\n",
     "bad.isd:3:13: error: mass 'body' is 0 at the parameters' defaults; a mass must be positive"},
    {"NegativeStiffnessDefault", "network n\nparam k = -5\nspring s p ground k = k\nroad p\n",
     "bad.isd:3:23: error: spring 's' has stiffness k = -5 at the parameters' defaults; it must not be negative"},
    {"NegativeDampingLiteral", kHead + "damper d p ground c = -1\n",
     "bad.isd:5:23: error: damper 'd' has damping c = -1 at the parameters' defaults; it must not be negative"},
    {"NegativeInertanceExpression", kHead + "inerter i p ground b = k - 3\n",
     "bad.isd:5:24: error: inerter 'i' has inertance b = -2 at the parameters' defaults; it must not be negative"},
    // strtod flags subnormal results with ERANGE; they are finite numbers.
    {"NumberUnderflowingToZero", kHead + "damper d p ground c = 1e-400\n",
     "bad.isd:5:23: error: number out of range '1e-400'"},
};

INSTANTIATE_TEST_SUITE_P(Golden, ParserErrors, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<Case>& param_info) {
                           return std::string(param_info.param.name);
                         });

// Issue #13: what check_determinacy() (called by derive(), not by the reader: admittance() takes
// port networks whose terminals one element touches) refuses. These passed derive() and failed
// only after a compile, with an eigenvalue message.
std::string determinacy_error_of(const std::string& text) {
  try {
    check_determinacy(parse_network(text, "bad.isd"));
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

class DeterminacyErrors : public ::testing::TestWithParam<Case> {};

TEST_P(DeterminacyErrors, ExactMessage) { EXPECT_EQ(determinacy_error_of(GetParam().text), GetParam().message); }

const Case kDeterminacyCases[] = {
    {"ZeroInertanceDefaultPassedDerive",
     "network n\nparam b = 0 [0, 300]\nparam m = 1\nmass body top m\ninerter i top mid b = b\n"
     "damper d mid road c = 1\nspring s top road k = 1\nroad road\n",
     "bad.isd:5:23: error: inerter 'i' has inertance b = 0 at the parameters' defaults, and it gives the massless node "
     "'mid' its only inertia: the node's acceleration is not determined (use a positive default)"},
    {"MistypedNodeUsedByOneElement",
     "network n\nparam m = 1\nmass body wheel m\nspring tyre wheel road k = 1\nspring s wheel ground k = 1\n"
     "damper d wheell ground c = 1\nroad road\n",
     "bad.isd:6:10: error: node 'wheell' carries no mass and only damper 'd' touches it: that element can carry no "
     "force and nothing fixes the node's motion (did you mean 'wheel'?)"},
    {"MistypedGroundUsedByOneElement", kHead + "damper d p grund c = k\n",
     "bad.isd:5:12: error: node 'grund' carries no mass and only damper 'd' touches it: that element can carry no "
     "force and nothing fixes the node's motion (did you mean 'ground'?)"},
    {"DanglingSpringFromTheRoadNode", kHead + "spring t p loose k = k\n",
     "bad.isd:5:12: error: node 'loose' carries no mass and only spring 't' touches it: that element can carry no "
     "force and nothing fixes the node's motion (connect it to a second element or give it a mass)"},
    {"DanglingSpringBetweenTwoMasslessNodes", kHead + "spring t a b k = k\n",
     "bad.isd:5:10: error: node 'a' carries no mass and only spring 't' touches it: that element can carry no force "
     "and nothing fixes the node's motion (connect it to a second element or give it a mass)"},
    {"DanglingInerter", kHead + "mass body q k\nspring t q p k = k\ninerter i q free b = k\n",
     "bad.isd:7:13: error: node 'free' carries no mass and only inerter 'i' touches it: that element can carry no "
     "force and nothing fixes the node's motion (connect it to a second element or give it a mass)"},
};

INSTANTIATE_TEST_SUITE_P(Golden, DeterminacyErrors, ::testing::ValuesIn(kDeterminacyCases),
                         [](const ::testing::TestParamInfo<Case>& param_info) {
                           return std::string(param_info.param.name);
                         });

// The same texts are fine for the reader alone: a port network for admittance() is one.
TEST(DeterminacyErrorsAreNotParseErrors, PortNetworksStillParse) {
  for (const Case& c : kDeterminacyCases) EXPECT_EQ(error_of(c.text), "(no error)") << c.name;
}

TEST(ParserErrorsDeep, TenThousandDeepNestingFailsAtTheLimit) {
  const std::string deep = std::string(10000, '(') + "k" + std::string(10000, ')');
  EXPECT_EQ(error_of(kHead + "damper d p ground c = " + deep + "\n"),
            "bad.isd:5:223: error: expression nested too deeply (more than 200 levels)");
  // Unary signs and powers count as nesting too: they recurse just like parentheses.
  EXPECT_EQ(error_of(kHead + "damper d p ground c = " + std::string(10000, '-') + "k\n"),
            "bad.isd:5:223: error: expression nested too deeply (more than 200 levels)");
  std::string tower = "k";
  for (int i = 0; i < 5000; ++i) tower += "^k";
  EXPECT_EQ(error_of(kHead + "damper d p ground c = " + tower + "\n"),
            "bad.isd:5:423: error: expression nested too deeply (more than 200 levels)");
}

TEST(ParserErrorsDeep, MegabyteLineOfGarbageFailsAtItsFirstBadToken) {
  const std::string junk(1 << 20, '@');
  EXPECT_EQ(error_of(kHead + "damper d p ground c = k + " + junk + "\n"),
            "bad.isd:5:27: error: unexpected character '@'");
}

TEST(ParserErrorsDeep, FileThatCannotBeOpened) {
  try {
    parse_network_file("/nonexistent/dir/x.isd");
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/dir/x.isd: error: cannot open the network file");
    EXPECT_EQ(e.loc().line, 0);
  }
}

// An ifstream opens a directory and reads nothing, so a directory was called an empty network file.
TEST(ParserErrorsDeep, DirectoryWasCalledAnEmptyFile) {
  const std::string dir = ::testing::TempDir();
  try {
    parse_network_file(dir);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.message(), "is a directory, not a network file") << e.what();
    EXPECT_EQ(e.loc().line, 0);
  }
}

// 1e-308 is subnormal: strtod sets ERANGE, and the reader called the literal out of range. In an
// expression it is an exact rational and fine; a parameter value that small is refused by name,
// because GiNaC cannot turn a subnormal double back into a number.
TEST(ParserErrorsDeep, SubnormalNumberWasCalledOutOfRange) {
  const Network net = parse_network("network n\nparam k = 1\nspring s p ground k = k + 1e-308\nroad p\n");
  EXPECT_EQ(evaluate(*net.elements[0].coefficient, net.defaults()), 1.0);
  EXPECT_EQ(error_of("network n\nparam k = 1e-308\nspring s p ground k = k\nroad p\n"),
            "bad.isd:2:11: error: number too small for a parameter value (non-zero values must be at least "
            "2.2250738585072014e-308 in magnitude)");
  EXPECT_EQ(parse_network("network n\nparam k = 3e-308\nspring s p ground k = k\nroad p\n").params[0].value, 3e-308);
}

}  // namespace
}  // namespace isd::synth::test
