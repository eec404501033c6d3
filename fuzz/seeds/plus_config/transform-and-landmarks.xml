<PlusConfiguration>
  <Transform From="Phantom" To="Reference" Matrix="1 0 0 10 0 1 0 -20 0 0 1 30.5 0 0 0 1" Error="0.25" Date="2026"/>
  <Landmarks>
    <Landmark Name="a" Position="1 2 3"/>
    <Landmark Name="b" Position="4 5 6"/>
    <Landmark Name="c" Position="7 8 9"/>
  </Landmarks>
</PlusConfiguration>
