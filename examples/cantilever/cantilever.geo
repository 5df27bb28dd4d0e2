// A cantilever beam, L = 1 m, depth H = 0.1 m, 100 x 10 quadrilaterals.
// Physical groups: "beam" (elements), "root" (clamped end), "tip" (loaded end).
L = 1.0;
H = 0.1;
Point(1) = {0, -H/2, 0};
Point(2) = {L, -H/2, 0};
Point(3) = {L, H/2, 0};
Point(4) = {0, H/2, 0};
Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};
Transfinite Curve{1, 3} = 101;
Transfinite Curve{2, 4} = 11;
Transfinite Surface{1};
Recombine Surface{1};
Physical Surface("beam") = {1};
Physical Curve("root") = {4};
Physical Curve("tip") = {2};
