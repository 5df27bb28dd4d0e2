// The tutorial's sample as a Gmsh script: 50 mm x 100 mm, 12 x 24 cells of two triangles each
// (the mesh main.cpp builds with structured_rectangle). Physical groups: "body" (elements),
// "top", "bottom" (the platens), "corner_ll" (held sideways).
W = 0.05;
H = 0.1;
Point(1) = {0, 0, 0};
Point(2) = {W, 0, 0};
Point(3) = {W, H, 0};
Point(4) = {0, H, 0};
Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};
Transfinite Curve{1, 3} = 13;
Transfinite Curve{2, 4} = 25;
Transfinite Surface{1};
Physical Surface("body") = {1};
Physical Curve("bottom") = {1};
Physical Curve("top") = {3};
Physical Point("corner_ll") = {1};
