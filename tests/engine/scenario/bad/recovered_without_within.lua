-- error: expect{} recovered: within is missing
-- line: 3
expect{ recovered = {position_error = 0.3} }
