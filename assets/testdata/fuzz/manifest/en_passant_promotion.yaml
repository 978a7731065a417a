%YAML:1.0
---
name: "En passant and promotion (from a FEN), bright light"
camera: "camera.yaml"
start_fen: "4k3/1P6/8/8/5p2/8/4P3/4K3 w - - 0 1"
square_size_m: 4.0000000000000001e-02
border_width_m: 3.5000000000000003e-02
quad_decimate: 1.
stable_frames: 2
frames:
   - "000.jpg"
   - "001.jpg"
   - "002.jpg"
   - "003.jpg"
   - "004.jpg"
   - "005.jpg"
   - "006.jpg"
   - "007.jpg"
   - "008.jpg"
   - "009.jpg"
   - "010.jpg"
   - "011.jpg"
   - "012.jpg"
   - "013.jpg"
   - "014.jpg"
   - "015.jpg"
   - "016.jpg"
promotions:
   - q
expected_uci:
   - e2e4
   - f4e3
   - b7b8q
   - e8f7
   - b8b3
   - f7g6
