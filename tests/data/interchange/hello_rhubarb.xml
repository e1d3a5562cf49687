<?xml version="1.0" encoding="utf-8"?>
<rhubarbResult>
  <metadata>
    <soundFile>hello.wav</soundFile>
    <duration>1.05</duration>
  </metadata>
  <mouthCues>
    <mouthCue start="0.00" end="0.05">X</mouthCue>
    <mouthCue start="0.05" end="0.27">D</mouthCue>
    <mouthCue start="0.27" end="0.31">C</mouthCue>
    <mouthCue start="0.31" end="0.43">B</mouthCue>
    <mouthCue start="0.43" end="0.47">X</mouthCue>
    <mouthCue start="0.47" end="0.62">A</mouthCue>
    <mouthCue start="0.62" end="0.75">F</mouthCue>
    <mouthCue start="0.75" end="0.90">G</mouthCue>
    <mouthCue start="0.90" end="1.05">H</mouthCue>
  </mouthCues>
</rhubarbResult>
