// A bird-like wing planform in the wing frame, millimetres: x spanwise from the root leading
// edge, y chordwise aft, z the wing normal (x × y). Curved leading edge (the spar follows it),
// tapered chord, rounded tip, a straight root chord. Semi-span 300 mm, root chord 120 mm.
// Meshed into quadrangles (all-quad subdivision, which halves the element size lc):
//   gmsh -2 -format msh41 -setnumber lc 24 bird-wing.geo -o bird-wing-coarse.msh
//   gmsh -2 -format msh41 -setnumber lc 12 bird-wing.geo -o bird-wing-fine.msh
If (!Exists(lc))
  lc = 24;
EndIf
Point(1) = {0, 0, 0, lc};      // root leading edge (the hinge on the rocker)
Point(2) = {110, -7, 0, lc};
Point(3) = {220, -3, 0, lc};
Point(4) = {280, 12, 0, lc};   // end of the spar
Point(5) = {300, 38, 0, lc};   // tip
Point(6) = {284, 62, 0, lc};
Point(7) = {190, 84, 0, lc};
Point(8) = {90, 108, 0, lc};
Point(9) = {0, 120, 0, lc};    // root trailing edge
Spline(1) = {1, 2, 3, 4};      // leading edge
Spline(2) = {4, 5, 6};         // rounded tip
Spline(3) = {6, 7, 8, 9};      // trailing edge
Line(4) = {9, 1};              // root chord
Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};
Mesh.Algorithm = 6;            // frontal-Delaunay
Mesh.RecombineAll = 1;
Mesh.SubdivisionAlgorithm = 1; // all quadrangles
Physical Surface("membrane") = {1};
Physical Curve("spar") = {1};
Physical Curve("root") = {4};
Physical Point("root_le") = {1};
