/*--------------------------------*- C++ -*----------------------------------*\
| Written by teevtol 0.1.0 (edit freely; `teevtol cases` rewrites it)        |
\*---------------------------------------------------------------------------*/
FoamFile
{
    version     2.0;
    format      ascii;
    class       volScalarField;
    location    "0";
    object      k;
}

// Inflow: |U| = 8 m/s towards 90 deg from +x; I = 5 %, l = 10.5 m (0.07 x domain height),
// k = 1.5 (I U)^2 = 0.24, epsilon = Cmu^0.75 k^1.5 / l = 0.00184 (Cmu = 0.09).
dimensions      [0 2 -2 0 0 0 0];

internalField   uniform 0.24;

boundaryField
{
    xmin        { type slip; } // side
    xmax        { type slip; } // side
    ymin        { type fixedValue; value uniform 0.24; } // inlet
    ymax        { type zeroGradient; } // outlet
    top         { type slip; }
    ground      { type kqRWallFunction; value uniform 0.24; }
    "buildings.*" { type kqRWallFunction; value uniform 0.24; }
}
