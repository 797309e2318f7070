# §1.3.6 case 4: right hand at a critical distance from B (expected failure).
human: {right_hand: {center: [0.0, 0.26, 0.5]}}
