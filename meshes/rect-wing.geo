// The study's trapezoidal wing (cases/baseline.json: semi-span 300 mm, root chord 120 mm,
// tip chord 80 mm) in the wing frame, millimetres: x spanwise from the root leading edge,
// y chordwise aft, z the wing normal. Structured 24 x 6 quadrangles, the same grid flapmodal
// generates for the actuator's wing ("elements": [24, 6]).
Point(1) = {0, 0, 0};
Point(2) = {300, 0, 0};
Point(3) = {300, 80, 0};
Point(4) = {0, 120, 0};
Line(1) = {1, 2};   // leading edge (spar)
Line(2) = {2, 3};   // tip chord
Line(3) = {3, 4};   // trailing edge
Line(4) = {4, 1};   // root chord
Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};
Transfinite Curve{1, 3} = 25;
Transfinite Curve{2, 4} = 7;
Transfinite Surface{1} = {1, 2, 3, 4};
Recombine Surface{1};
Physical Surface("membrane") = {1};
Physical Curve("spar") = {1};
Physical Curve("root") = {4};
Physical Point("root_le") = {1};
