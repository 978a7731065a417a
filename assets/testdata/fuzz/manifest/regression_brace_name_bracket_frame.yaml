%YAML:1.0
---
name: "{Scandinavian, dim light, side gradient, oblique side view"
camera: "camera.yaml"
start_fen: rnbqkbnr/pppppppp/8/8/8/8/PPPPPPPP/RNBQKBNR w KQkq - 0 1
square_size_m: 4.0000000000000001e-02
border_width_m: 3.5000000000000003e-02
quad_decimate: 1.
stable_frames: 2
frames:
   - "]000.jpg"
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
   - "017.jpg"
   - "018.jpg"
   - "019.jpg"
   - "020.jpg"
   - "021.jpg"
   - "022.jpg"
   - "023.jpg"
   - "024.jpg"
   - "025.jpg"
promotions:
   []
expected_uci:
   - e2e4
   - d7d5
   - e4d5
   - d8d5
   - b1c3
   - 5a5
   - d2d4
   - g8f6
   - g1f3
   - c8f5
   - f1c4
   - e7e6
