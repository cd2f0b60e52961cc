/*--------------------------------*- C++ -*----------------------------------*\
| Written by teevtol 0.1.0 (edit freely; `teevtol cases` rewrites it)        |
\*---------------------------------------------------------------------------*/
FoamFile
{
    version     2.0;
    format      ascii;
    class       volScalarField;
    location    "0";
    object      p;
}

dimensions      [0 2 -2 0 0 0 0];

internalField   uniform 0;

boundaryField
{
    xmin        { type slip; } // side
    xmax        { type slip; } // side
    ymin        { type zeroGradient; } // inlet
    ymax        { type fixedValue; value uniform 0; } // outlet
    top         { type slip; }
    ground      { type zeroGradient; }
    "buildings.*" { type zeroGradient; }
}
